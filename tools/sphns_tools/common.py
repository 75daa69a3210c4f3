"""Shared parts of the validation scripts (sphns_tools.validate_*, sphns_tools.plot_dam_break_front).

Reading inputs: read_table() (CSV with '#' comment lines and one header line), read_columns(),
parse_runs() (LABEL=DIR arguments), read_config() (a run's config.toml), read_vtp() (the
particles_*.vtp snapshots of src/io/vtk.cpp). Reporting: markdown_table(), percent(), verdict(),
emit() (stdout and --markdown), pyplot(). A user error (missing or malformed input) is a
UserError; run_main() turns it into one line on stderr and exit status 2, without a traceback.
"""
import argparse
import csv
import math
import os
import sys

EXIT_USER_ERROR = 2


class UserError(Exception):
    """A problem with the user's input: the message names the file or argument and the fault."""


def run_main(main):
    """sys.exit(main()), a UserError as 'SCRIPT: message' on stderr and exit status 2."""
    try:
        sys.exit(main())
    except UserError as e:
        print("%s: %s" % (os.path.basename(sys.argv[0]), e), file=sys.stderr)
        sys.exit(EXIT_USER_ERROR)


def _open_text(path):
    try:
        with open(path) as f:
            return f.readlines()
    except OSError as e:
        raise UserError("%s: cannot read (%s)" % (path, e.strerror or e)) from None
    except UnicodeDecodeError:
        raise UserError("%s: not a text file" % path) from None


def read_table(path):
    """(header, rows of floats) from a CSV with '#' comment lines and one header line.

    Every row must have as many numeric fields as the header ('nan' is a number); anything else
    is a UserError naming the file and line."""
    numbered = [(i + 1, l) for i, l in enumerate(_open_text(path))
                if not l.startswith("#") and l.strip()]
    if not numbered:
        raise UserError("%s: empty (no header line)" % path)
    header = [h.strip() for h in next(csv.reader([numbered[0][1]]))]
    rows = []
    for line_number, fields in zip((n for n, _ in numbered[1:]),
                                   csv.reader(l for _, l in numbered[1:])):
        if len(fields) != len(header):
            raise UserError("%s:%d: %d fields, the header has %d"
                            % (path, line_number, len(fields), len(header)))
        try:
            rows.append([float(x) for x in fields])
        except ValueError:
            raise UserError("%s:%d: a field is not a number" % (path, line_number)) from None
    if not rows:
        raise UserError("%s: no data rows" % path)
    return header, rows


def read_columns(path, names=None):
    """{column name: list of floats} of read_table(path); names, when given, must all be there."""
    header, rows = read_table(path)
    missing = [n for n in names or () if n not in header]
    if missing:
        raise UserError("%s: no column %s (it has %s)"
                        % (path, ", ".join(missing), ", ".join(header)))
    return {name: [r[i] for r in rows] for i, name in enumerate(header)}


def parse_runs(items, need_directory=True):
    """[(label, path)] from 'LABEL=PATH' arguments; the path must be a directory by default."""
    runs = []
    for item in items:
        # The label may itself contain '=' (d0=H/30): the path follows the last '=' that leaves
        # an existing path, else the last '='.
        cuts = [i for i, c in enumerate(item) if c == "="]
        cut = next((i for i in reversed(cuts) if os.path.exists(item[i + 1:])),
                   cuts[-1] if cuts else -1)
        label, path = item[:cut], item[cut + 1:]
        if cut < 0 or not label or not path:
            raise UserError("%r: give a run as LABEL=DIR (for example d0=H/30=out/p30)" % item)
        if need_directory and not os.path.isdir(path):
            raise UserError("%s: not a directory (run %s)" % (path, label))
        runs.append((label, path))
    labels = [label for label, _ in runs]
    if len(set(labels)) != len(labels):
        raise UserError("the run labels must differ (%s)" % ", ".join(labels))
    return runs


def run_file(directory, name):
    """directory/name, which must exist."""
    path = os.path.join(directory, name)
    if not os.path.isfile(path):
        raise UserError("%s: no such file (is %s the output directory of a run?)"
                        % (path, directory))
    return path


def read_config(path):
    """The run's config.toml as nested dicts (tomllib, Python >= 3.11)."""
    import tomllib
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except OSError as e:
        raise UserError("%s: cannot read (%s)" % (path, e.strerror or e)) from None
    except tomllib.TOMLDecodeError as e:
        raise UserError("%s: not valid TOML (%s)" % (path, e)) from None


def config_value(config, path, dotted):
    """config['a']['b'] for dotted 'a.b' as a float; a UserError naming the file when absent."""
    value = config
    for part in dotted.split("."):
        if not isinstance(value, dict) or part not in value:
            raise UserError("%s: no key %s" % (path, dotted))
        value = value[part]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise UserError("%s: %s is not a number" % (path, dotted))
    return float(value)


_VTK_TYPES = {"Float32": "<f4", "Float64": "<f8", "Int32": "<i4", "UInt32": "<u4",
              "UInt8": "u1", "Int64": "<i8", "UInt64": "<u8"}


def read_vtp(path):
    """{array name: numpy array} of a VTK XML PolyData file with raw appended data and UInt64
    block headers, as src/io/vtk.cpp writes it; the points are under 'points', vectors have
    shape (n, components), and the FieldData TimeValue (when there) is a float 'TimeValue'."""
    import re
    import numpy as np
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise UserError("%s: cannot read (%s)" % (path, e.strerror or e)) from None
    start = data.find(b'<AppendedData encoding="raw">')
    underscore = data.find(b"_", start)
    if start < 0 or underscore < 0 or b'header_type="UInt64"' not in data[:start]:
        raise UserError("%s: not a VTK PolyData file with raw appended data and UInt64 headers"
                        % path)
    base = underscore + 1
    arrays = {}
    for m in re.finditer(rb"<DataArray([^>]*)/>", data[:start]):
        attrs = dict(re.findall(r'(\w+)="([^"]*)"', m.group(1).decode()))
        name = attrs.get("Name", "points")
        if attrs.get("format") != "appended" or attrs.get("type") not in _VTK_TYPES:
            continue
        offset = base + int(attrs["offset"])
        if offset + 8 > len(data):
            raise UserError("%s: array %s lies past the end of the file" % (path, name))
        size = int(np.frombuffer(data, "<u8", 1, offset)[0])
        dtype = np.dtype(_VTK_TYPES[attrs["type"]])
        if offset + 8 + size > len(data) or size % dtype.itemsize:
            raise UserError("%s: array %s is truncated" % (path, name))
        values = np.frombuffer(data, dtype, size // dtype.itemsize, offset + 8)
        components = int(attrs.get("NumberOfComponents", "1"))
        arrays[name] = values.reshape(-1, components) if components > 1 else values
    time = re.search(rb'Name="TimeValue"[^>]*format="ascii">([^<]*)<', data[:start])
    if time:
        try:
            arrays["TimeValue"] = float(time.group(1))
        except ValueError:
            raise UserError("%s: TimeValue is not a number" % path) from None
    return arrays


def percent(x, digits=1, signed=True):
    """'+1.2%' for 0.012 ('1.2%' unsigned); 'n/a' for None or NaN."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "n/a"
    return ("%+.*f%%" if signed else "%.*f%%") % (digits, 100 * x)


def verdict(met):
    """'met', 'missed', or 'n/a' for None."""
    return "n/a" if met is None else ("met" if met else "missed")


def markdown_table(headers, rows):
    """A markdown table: a header row, the separator, one line per row (cells as strings)."""
    lines = ["| " + " | ".join(headers) + " |", "|" + " --- |" * len(headers)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def emit(text, markdown_path=None, quiet=False):
    """Print text to stdout (unless quiet) and, with markdown_path, write it there as well."""
    if not quiet:
        sys.stdout.write(text)
    if markdown_path:
        write_text(markdown_path, text)


def write_text(path, text):
    try:
        with open(path, "w") as f:
            f.write(text)
    except OSError as e:
        raise UserError("%s: cannot write (%s)" % (path, e.strerror or e)) from None


def pyplot():
    """matplotlib.pyplot on the Agg backend; a UserError when matplotlib is missing."""
    try:
        import matplotlib
    except ImportError:
        raise UserError("--png needs matplotlib (Debian: python3-matplotlib)") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def runs_parser(doc, png_help="write the figure here"):
    """The argument parser of a validation script: LABEL=DIR runs, --png, --markdown."""
    ap = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("runs", nargs="+", metavar="LABEL=DIR", help="run output directories")
    ap.add_argument("--png", help=png_help)
    ap.add_argument("--markdown", help="write the tables here as well")
    ap.add_argument("--quiet", action="store_true",
                    help="print nothing (the tables go to --markdown only): sphns run's call")
    return ap


def save_figure(fig, path):
    """fig laid out (tight) to path, then closed; a UserError naming the file when it cannot be
    written."""
    import matplotlib.pyplot as plt
    fig.tight_layout()
    try:
        fig.savefig(path, dpi=120)
    except OSError as e:
        raise UserError("%s: cannot write (%s)" % (path, e.strerror or e)) from None
    finally:
        plt.close(fig)
