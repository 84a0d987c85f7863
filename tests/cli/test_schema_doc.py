#!/usr/bin/python3
"""docs/scenario-reference.md is current (ctest: cli.schema_doc_current).

usage: test_schema_doc.py PDLEE_BINARY PATH/TO/docs/scenario-reference.md

The reference is generated from the schema table in src/pdlee/scenario/schema.cpp; this test
fails when the committed file differs from what `pdlee schema` prints now.
"""
import difflib
import os
import subprocess
import sys

if len(sys.argv) != 3:
    sys.exit(__doc__)
pdlee, doc = sys.argv[1], sys.argv[2]
regen = (f"{os.path.abspath(pdlee)} schema > {os.path.abspath(doc)}\n"
         f"    (from the source root: build/pdlee schema > docs/scenario-reference.md)")

p = subprocess.run([pdlee, "schema"], capture_output=True, timeout=60)
if p.returncode != 0:
    print(f"FAIL: `pdlee schema` exited {p.returncode}: {p.stderr.decode(errors='replace')}")
    sys.exit(1)
print(f"ok: `pdlee schema` exits 0 ({len(p.stdout)} bytes)")
generated = p.stdout
if not os.path.isfile(doc):
    print(f"FAIL: {doc} does not exist; generate it with:\n    {regen}")
    sys.exit(1)
with open(doc, "rb") as f:
    committed = f.read()
if committed != generated:
    a = committed.decode(errors="replace").splitlines(keepends=True)
    b = generated.decode(errors="replace").splitlines(keepends=True)
    diff = "".join(difflib.unified_diff(a, b, fromfile=doc, tofile="pdlee schema", n=1))
    print(diff[:6000] + ("\n... (diff truncated)" if len(diff) > 6000 else ""))
    print(f"FAIL: {doc} differs from `pdlee schema` (the schema table changed); regenerate it with:\n    {regen}")
    sys.exit(1)
print(f"ok: {doc} equals the output of `pdlee schema` byte for byte")
print("PASS")
