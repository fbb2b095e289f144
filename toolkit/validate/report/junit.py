"""JUnit XML: a test suite per file, a test case per rule that fired, errors as failures.

A clean file is one passing test case, so CI dashboards count every validated file.
"""

from __future__ import annotations

from xml.etree import ElementTree as ET

from ...findings import Severity
from ..engine import Report


def render(report: Report) -> str:
    suites = ET.Element("testsuites", name="locomo validate")
    total = failures = 0
    for result in report.files:
        errors = [f for f in result.findings if f.severity is Severity.ERROR]
        suite = ET.SubElement(suites, "testsuite", name=result.file)
        cases = 0
        for f in result.findings:
            if f.severity is Severity.INFO:
                continue
            cases += 1
            case = ET.SubElement(suite, "testcase", classname=result.file,
                                 name=f"{f.rule} {f.line}:{f.column}")
            tag = "failure" if f.severity is Severity.ERROR else "system-out"
            node = ET.SubElement(case, tag)
            if tag == "failure":
                node.set("type", f.rule)
                node.set("message", f.message)
            node.text = f.text()
        if cases == 0:
            ET.SubElement(suite, "testcase", classname=result.file, name="valid")
            cases = 1
        suite.set("tests", str(cases))
        suite.set("failures", str(len(errors)))
        suite.set("errors", "0")
        total += cases
        failures += len(errors)
    suites.set("tests", str(total))
    suites.set("failures", str(failures))
    ET.indent(suites)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(suites, encoding="unicode") + "\n"
