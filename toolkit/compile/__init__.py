"""Compiled tables: the compiler (animation set -> tables) and the runtime loader.

``load_tables`` needs only numpy: it imports neither YAML nor the validator. Import the compiler
from ``toolkit.compile.compiler``.
"""

from .check import load_tables
from .tables import FORMAT_VERSION, Csr, Tables, tables_from_json, tables_from_npz

__all__ = ["FORMAT_VERSION", "Csr", "Tables", "load_tables", "tables_from_json", "tables_from_npz"]
