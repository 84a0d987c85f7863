#!/usr/bin/python3
"""A generated doc page is current (ctest: cli.schema_doc_current, cli.columns_doc_current).

usage: test_schema_doc.py PDLEE_BINARY PATH/TO/DOC.md [SUBCOMMAND]

docs/scenario-reference.md is `pdlee schema` (the schema table, src/pdlee/scenario/schema.cpp);
docs/outputs.md is `pdlee columns` (the column table, src/pdlee/solver/observers/columns.cpp).
This test fails when the committed file differs from what the subcommand (default: schema)
prints now.
"""
import difflib
import os
import subprocess
import sys

if len(sys.argv) not in (3, 4):
    sys.exit(__doc__)
pdlee, doc = sys.argv[1], sys.argv[2]
cmd = sys.argv[3] if len(sys.argv) == 4 else "schema"
regen = (f"{os.path.abspath(pdlee)} {cmd} > {os.path.abspath(doc)}\n"
         f"    (from the source root: build/pdlee {cmd} > docs/{os.path.basename(doc)})")

p = subprocess.run([pdlee, cmd], capture_output=True, timeout=60)
if p.returncode != 0:
    print(f"FAIL: `pdlee {cmd}` exited {p.returncode}: {p.stderr.decode(errors='replace')}")
    sys.exit(1)
print(f"ok: `pdlee {cmd}` exits 0 ({len(p.stdout)} bytes)")
generated = p.stdout
if not os.path.isfile(doc):
    print(f"FAIL: {doc} does not exist; generate it with:\n    {regen}")
    sys.exit(1)
with open(doc, "rb") as f:
    committed = f.read()
if committed != generated:
    a = committed.decode(errors="replace").splitlines(keepends=True)
    b = generated.decode(errors="replace").splitlines(keepends=True)
    diff = "".join(difflib.unified_diff(a, b, fromfile=doc, tofile=f"pdlee {cmd}", n=1))
    print(diff[:6000] + ("\n... (diff truncated)" if len(diff) > 6000 else ""))
    print(f"FAIL: {doc} differs from `pdlee {cmd}` (its table changed); regenerate it with:\n    {regen}")
    sys.exit(1)
print(f"ok: {doc} equals the output of `pdlee {cmd}` byte for byte")
print("PASS")
