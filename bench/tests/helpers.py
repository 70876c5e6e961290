"""Fixture loading and Markdown table parsing for the report tests."""
import copy
import unittest
import json
from pathlib import Path

from onlinesurg_bench import common

FIXTURES = Path(__file__).resolve().parent / "fixtures"


def fixture(component):
    with open(FIXTURES / f"{component}.json") as f:
        return json.load(f)


def goals():
    return common.load_goals()


def tables(lines):
    """Every Markdown table of a report as (header cells, list of row cells)."""
    found, current = [], None
    for line in lines:
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if current is None:
                current = (cells, [])
                found.append(current)
            elif not all(set(c) <= set("-:") for c in cells):
                current[1].append(cells)
        else:
            current = None
    return found


def table_with(lines, first_header):
    """The rows of the first table whose first header cell is first_header, as dicts by header."""
    for header, rows in tables(lines):
        if header[0] == first_header:
            return [dict(zip(header, r)) for r in rows]
    raise AssertionError(f"no table headed {first_header!r}")


def modified(data, edit):
    """A deep copy of data changed by edit(copy)."""
    d = copy.deepcopy(data)
    edit(d)
    return d


class ReportTest(unittest.TestCase):
    """Base of a component's report tests: `module` is the onlinesurg_bench module under test,
    self.data its fixture, render() its report on the shared goals."""

    module = None

    def setUp(self):
        self.data = fixture(self.module.__name__.rsplit(".", 1)[-1])

    def render(self, data=None):
        return self.module.render(data or self.data, goals())
