#!/usr/bin/python3
"""Validates reports of `bodyskin reconstruct --report` against src/report/report.schema.json.

usage: validate_report.py REPORT.json... [--schema FILE]

Prints one line per report, "REPORT: valid" or "REPORT: <path in the JSON>: <why>" for each
violation, and exits 1 when any report is invalid (2 on a usage or read error). Debian's
python3-jsonschema (tools/install-deps.sh).
"""
import json
import pathlib
import sys

import jsonschema

SCHEMA = pathlib.Path(__file__).resolve().parent.parent / "src" / "report" / "report.schema.json"


def main(argv):
    args = list(argv)
    schema_path = SCHEMA
    if "--schema" in args:
        i = args.index("--schema")
        if i + 1 >= len(args):
            print("usage: validate_report.py REPORT.json... [--schema FILE]", file=sys.stderr)
            return 2
        schema_path = pathlib.Path(args[i + 1])
        del args[i:i + 2]
    if not args:
        print("usage: validate_report.py REPORT.json... [--schema FILE]", file=sys.stderr)
        return 2
    try:
        schema = json.loads(schema_path.read_text())
        jsonschema.Draft202012Validator.check_schema(schema)
    except (OSError, ValueError, jsonschema.SchemaError) as e:
        print(f"error: {schema_path}: {e}", file=sys.stderr)
        return 2
    validator = jsonschema.Draft202012Validator(schema)
    status = 0
    for path in args:
        try:
            report = json.loads(pathlib.Path(path).read_text())
        except (OSError, ValueError) as e:
            print(f"error: {path}: {e}", file=sys.stderr)
            return 2
        errors = sorted(validator.iter_errors(report), key=lambda e: list(e.absolute_path))
        if not errors:
            print(f"{path}: valid")
        for e in errors:
            where = "/".join(str(p) for p in e.absolute_path) or "(top)"
            print(f"{path}: {where}: {e.message}")
            status = 1
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
