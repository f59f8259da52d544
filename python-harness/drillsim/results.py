"""Simulation results as CSV files with units in the header.

Format (one header line, then one line per sample)::

    time [s],bit_speed [rad/s],surface_torque [N.m],stuck
    0.0,0.0,0.0,true
    0.001,1.25e-05,312.5,false

* Column headers are ``name [unit]``; a variable without a unit (Booleans,
  enumerations, or when no modelDescription is given) is just ``name``.
* Reals are written with Python's shortest round-trip repr, so they always
  contain '.', 'e', 'nan' or 'inf' and read back bit for bit; Integers and
  Enumerations as plain integers; Booleans as ``true`` / ``false``.
* :func:`read_csv` restores the types from that lexical form: a column of
  true/false is bool, a column of plain integers int64, anything else float64.

pandas, spreadsheets and ``numpy.genfromtxt`` read the file as it is.
"""

import csv
import re

import numpy as np

__all__ = ["write_csv", "read_csv"]

_HEADER = re.compile(r"^\s*(?P<name>[^\[\]]+?)\s*(?:\[(?P<unit>[^\]]*)\])?\s*$")
_INT = re.compile(r"^[+-]?\d+$")


def _units_of(model_description):
    if model_description is None:
        return {"time": "s"}
    from .fmu import model_description as read, units

    md = model_description
    if not hasattr(md, "modelVariables"):
        md = read(md)
    return units(md)


def _column_text(values):
    if values.dtype == np.bool_:
        return ["true" if v else "false" for v in values.tolist()]
    if np.issubdtype(values.dtype, np.integer):
        return [str(v) for v in values.tolist()]
    return [repr(float(v)) for v in values.tolist()]


def write_csv(result, path, model_description=None, units=None):
    """Write a structured result array to ``path`` as CSV.

    Parameters
    ----------
    result : numpy structured array
        E.g. from :func:`drillsim.fmu.simulate`; one field per column, 1-D fields only.
    path : str or Path
    model_description : fmpy ModelDescription, or path of an FMU / modelDescription.xml, optional
        Source of the units in the header; without it only 'time [s]' has one.
    units : dict name -> unit, optional
        More units (e.g. the harness signals, :func:`drillsim.master.result_units`);
        they take precedence over the modelDescription's.

    Returns
    -------
    Path
        ``path``.
    """
    from pathlib import Path

    path = Path(path)
    names = result.dtype.names
    if not names:
        raise ValueError("write_csv needs a structured array (fields named after the variables)")
    unit = _units_of(model_description)
    unit.update(units or {})
    header = [f"{n} [{unit[n]}]" if unit.get(n) else n for n in names]
    columns = [_column_text(np.asarray(result[n])) for n in names]
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(header)
        writer.writerows(zip(*columns))
    return path


def _parse_column(cells, name):
    low = [c.strip().lower() for c in cells]
    if low and all(c in ("true", "false") for c in low):
        return np.array([c == "true" for c in low], dtype=bool)
    if low and all(_INT.match(c) for c in low):
        return np.array([int(c) for c in low], dtype=np.int64)
    try:
        return np.array([float(c) for c in low], dtype=float)
    except ValueError as exc:
        raise ValueError(f"column {name}: {exc}") from None


def read_csv(path, with_units=False):
    """Read a CSV written by :func:`write_csv`.

    Parameters
    ----------
    path : str or Path
    with_units : bool
        Also return the units.

    Returns
    -------
    numpy structured array, or (array, dict name -> unit) if ``with_units``
        Field types from the lexical form of the values (see the module docstring);
        units are '' where the header has none.
    """
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ValueError(f"{path}: empty file")
    names, unit = [], {}
    for cell in rows[0]:
        m = _HEADER.match(cell)
        if not m:
            raise ValueError(f"{path}: cannot read header cell {cell!r} (expected 'name [unit]')")
        names.append(m.group("name"))
        unit[m.group("name")] = m.group("unit") or ""
    body = rows[1:]
    for line, row in enumerate(body, start=2):
        if len(row) != len(names):
            raise ValueError(f"{path}:{line}: {len(row)} fields, header has {len(names)}")
    columns = [_parse_column([r[i] for r in body], n) for i, n in enumerate(names)]
    result = np.empty(len(body), dtype=[(n, c.dtype) for n, c in zip(names, columns)])
    for n, c in zip(names, columns):
        result[n] = c
    return (result, unit) if with_units else result
