"""The search's option table (sphns/search/options.hpp, sphns._sphns.SEARCH_OPTIONS) against the
three front ends that it names: the Python constructors' keywords (OPTIONS), the options of
`sphns neighbours` (its --help) and the [search] keys of a run configuration (`sphns run
--print-config`). Each front end must offer exactly the table's options that name it, so a
search option added to one front end and not to the table (or named differently) fails here.
The program is the build's, from the environment variable SPHNS_CLI that CTest sets."""

from __future__ import annotations

import os
import re
import subprocess

import pytest

from sphns import _sphns

# The options of `sphns neighbours` that are not the search's: its input, output and timing.
# --radii names the input's radius column; --max-memory is the former name of --memory-limit.
CLI_ONLY = {"--help", "--input", "--radii", "--output", "--moving", "--dim", "--repeat",
            "--summary", "--max-memory"}


def offered(front: str) -> list[str]:
    return [row[0] for row in _sphns.SEARCH_OPTIONS if front in row[2]]


def program() -> str:
    path = os.environ.get("SPHNS_CLI")
    if not path:
        pytest.fail("SPHNS_CLI (the sphns program) is not set; CTest sets it")
    return path


def test_table_rows_are_well_formed():
    names = [row[0] for row in _sphns.SEARCH_OPTIONS]
    assert len(names) == len(set(names))
    for name, flag, fronts, accepted, help_text in _sphns.SEARCH_OPTIONS:
        assert re.fullmatch(r"[a-z]+(_[a-z]+)*", name), name
        assert flag == "--" + name.replace("_", "-")
        assert fronts and set(fronts) <= {"config", "cli", "python"}, name
        assert accepted and help_text.endswith("."), name


def test_python_keywords_are_the_tables():
    assert [row[0] for row in _sphns.OPTIONS] == offered("python")
    # The docstrings' descriptions start with the table's meaning.
    meaning = {row[0]: row[4] for row in _sphns.SEARCH_OPTIONS}
    for name, _, _, description in _sphns.OPTIONS:
        assert description.startswith(meaning[name]), name


def test_cli_options_are_the_tables():
    text = subprocess.run([program(), "neighbours", "--help"], check=True, capture_output=True,
                          text=True).stdout
    flags = set(re.findall(r"^\s+(?:-h,)?((?:--[a-z-]+,?)+)", text, flags=re.M))
    flags = {f for group in flags for f in group.split(",") if f}
    table = {row[1] for row in _sphns.SEARCH_OPTIONS if "cli" in row[2]}
    assert flags - CLI_ONLY == table


def test_config_search_keys_are_the_tables():
    text = subprocess.run([program(), "run", "--print-config"], check=True, capture_output=True,
                          text=True).stdout
    section = text[text.index("[search]\n"):].split("\n\n")[0]
    keys = re.findall(r"^#?\s*([a-z_]+) =", section, flags=re.M)
    assert keys == offered("config")
