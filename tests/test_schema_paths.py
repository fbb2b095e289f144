"""The entry-by-entry schema path (large sets) reports exactly what the whole-document path does."""

from __future__ import annotations

import copy

from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import BASE, FUZZ, data_paths
from toolkit.animset import schema
from toolkit.animset.yamlload import load_text

BASE_DOC = load_text(BASE, "set.yaml")
VALUES = st.one_of(st.none(), st.booleans(), st.integers(-5, 5), st.floats(-1e3, 1e3),
                   st.text(max_size=5), st.lists(st.integers(), max_size=3),
                   st.dictionaries(st.text(max_size=3), st.integers(), max_size=2))




ALL_PATHS = [p for p in data_paths(BASE_DOC.data) if p]


def _mutate(data, path, action, value):
    data = copy.deepcopy(data)
    parent = data
    for step in path[:-1]:
        parent = parent[step]
    last = path[-1]
    if action == "delete":
        del parent[last]
    elif action == "replace":
        parent[last] = value
    elif action == "add" and isinstance(parent, dict):
        parent[f"extra_{last}"] = value
    return data


def _both(doc):
    saved = schema.LARGE_ENTRIES
    try:
        schema.LARGE_ENTRIES = 10**9
        whole = sorted((f.line, f.column, f.message) for f in schema.check(doc))
        schema.LARGE_ENTRIES = -1
        entries = sorted((f.line, f.column, f.message) for f in schema.check(doc))
    finally:
        schema.LARGE_ENTRIES = saved
    return whole, entries


@settings(max_examples=150 * FUZZ, deadline=None)
@given(path=st.sampled_from(ALL_PATHS), action=st.sampled_from(["delete", "replace", "add"]),
       value=VALUES)
def test_entry_path_matches_whole_document_path(path, action, value):
    doc = load_text(BASE, "set.yaml")
    doc.data = _mutate(doc.data, path, action, value)
    whole, entries = _both(doc)
    assert whole == entries


def test_both_paths_are_clean_on_a_valid_set():
    assert _both(load_text(BASE, "set.yaml")) == ([], [])
