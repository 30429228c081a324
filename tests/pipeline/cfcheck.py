"""cfchecker 4.1 on netCDF files, offline and without a system UDUNITS-2.

    python -m tests.pipeline.cfcheck FILE.nc ...      (from the repository root; exit 1 on an error)

cfchecker needs two things a bare machine with pip only does not have:
- the UDUNITS-2 C library, which its `cfunits` finds with ctypes.util.find_library("udunits2") at
  import. The cf-units wheel (a test dependency) ships one (cf_units.libs/libudunits2-*.so.*, which
  find_library cannot see under its hashed name) and its XML unit database (cf_units/etc/share):
  a system library is used where there is one, the wheel's otherwise.
- the CF standard name, area type and region tables, which it downloads by default: cf_tables/
  holds empty ones (our files use no standard name, area type or region).
It runs in its own interpreter (`check` starts one): the library is loaded at import and cfchecker
keeps module state.
"""

import ctypes.util
import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

TABLES = Path(__file__).resolve().parent / "cf_tables"
ROOT = Path(__file__).resolve().parents[2]
CATEGORIES = ("FATAL", "ERROR", "WARN")


def udunits2() -> tuple[str | None, str | None, str]:
    """(library path, XML database or None for the library's own, where it came from), or
    (None, None, why there is none)."""
    system = ctypes.util.find_library("udunits2")
    if system:
        return system, None, f"system library {system}"
    spec = importlib.util.find_spec("cf_units")
    if spec is None or spec.origin is None:
        return None, None, ("no libudunits2: not on the system (ctypes.util.find_library('udunits2') "
                            "is None) and the cf-units wheel, which bundles one, is not installed "
                            "(pip install -e '.[test]')")
    pkg = Path(spec.origin).parent
    libs = sorted((pkg.parent / "cf_units.libs").glob("libudunits2*.so*"))
    xml = pkg / "etc" / "share" / "udunits2.xml"
    if not libs or not xml.is_file():
        return None, None, (f"no libudunits2: not on the system and the cf-units install at {pkg} "
                            "bundles none (a wheel built against a system UDUNITS-2?)")
    return str(libs[0]), str(xml), f"the cf-units wheel's {libs[0].name}"


def check(paths) -> dict:
    """{file: {category: [message, ...]}} for FATAL, ERROR and WARN, from cfchecker in a fresh
    interpreter. RuntimeError when cfchecker cannot run at all."""
    r = subprocess.run([sys.executable, "-m", "tests.pipeline.cfcheck", "--json", *map(str, paths)],
                       capture_output=True, text=True, cwd=ROOT, timeout=300)
    if r.returncode not in (0, 1):
        raise RuntimeError(f"cfchecker did not run (exit {r.returncode}): {r.stderr[-2000:]}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def _messages(results: dict) -> dict:
    out = {c: [f"(global) {m}" for m in results["global"].get(c, [])] for c in CATEGORIES}
    for var, res in results["variables"].items():
        for c in CATEGORIES:
            out[c] += [f"{var}: {m}" for m in res.get(c, [])]
    return out


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    as_json = "--json" in argv
    files = [a for a in argv if a != "--json"]
    lib, xml, source = udunits2()
    if lib is None:
        print(source, file=sys.stderr)
        return 3
    if xml is not None:
        os.environ["UDUNITS2_XML_PATH"] = xml
        found = ctypes.util.find_library
        ctypes.util.find_library = lambda name: lib if name == "udunits2" else found(name)
    from cfchecker.cfchecks import CFChecker

    checker = CFChecker(cfStandardNamesXML=str(TABLES / "standard-name-table-empty.xml"),
                        cfAreaTypesXML=str(TABLES / "area-type-table-empty.xml"),
                        cfRegionNamesXML=str(TABLES / "region-names-empty.xml"),
                        version=None, silent=as_json)  # version None: the file's Conventions
    report = {}
    for f in files:
        try:
            report[f] = _messages(checker.checker(f))
        except SystemExit:  # cfchecker exits on a FATAL
            report[f] = _messages(checker.results)
        except Exception as e:  # noqa: BLE001 - cfchecker 4.1 crashes on some files (vlen strings)
            report[f] = _messages(checker.results)
            report[f]["FATAL"].append(f"(cfchecker crashed) {type(e).__name__}: {e}")
    if as_json:
        print(json.dumps(report))
    else:
        print(f"udunits2: {source}")
        for f, msgs in report.items():
            print(f"{f}: " + ", ".join(f"{len(msgs[c])} {c}" for c in CATEGORIES))
            for c in CATEGORIES:
                for m in msgs[c]:
                    print(f"  {c} {m}")
    return 1 if any(m["FATAL"] or m["ERROR"] for m in report.values()) else 0


if __name__ == "__main__":
    sys.exit(main())
