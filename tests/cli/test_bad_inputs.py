#!/usr/bin/python3
"""Bad scenario files must be refused cleanly: exit code 2, no crash, and a message that names
the file, the line, the key and what is wrong.

usage: test_bad_inputs.py PDLEE_BINARY FIXTURES_DIR

Every FIXTURES_DIR/*.yaml is a copy of tests/fixtures/good/small_block.yaml with one defect. Its
header comments say what the error must contain:

    # expect-line: N        the message starts with "FILE:N:" (omitted: the error has no line,
                            and the message must start with "FILE: error:")
    # expect-key: a.b.c     the message names "key 'a.b.c'" (omitted: it names no key)
    # expect-text: words    these words appear in the message (may be repeated)
    # expect-absent: words  these words do not (may be repeated; e.g. "1 lattice cells")

Each fixture is checked with `pdlee check FILE` and with `pdlee run FILE -o TMP --no-images
--progress none`. Then --set errors are checked against FIXTURES_DIR/../good/small_block.yaml.
Prints one line per failure and a summary; exits 1 if anything failed.
"""
import os
import re
import signal
import subprocess
import sys
import tempfile

if len(sys.argv) != 3:
    sys.exit(__doc__)
PDLEE = os.path.abspath(sys.argv[1])
FIXTURES = os.path.abspath(sys.argv[2])
GOOD = os.path.normpath(os.path.join(FIXTURES, "..", "good", "small_block.yaml"))
TIMEOUT = 120

checks = 0
failures = []


def fail(what, why, stderr=""):
    failures.append(what)
    print(f"FAIL {what}: {why}")
    if stderr:
        print("  stderr: " + stderr.strip().replace("\n", "\n          "))


def run_pdlee(args, cwd):
    try:
        p = subprocess.run([PDLEE] + args, cwd=cwd, capture_output=True, text=True, timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        return None, "", f"timed out after {TIMEOUT} s"
    return p.returncode, p.stdout, p.stderr


def describe_rc(rc):
    if rc is not None and rc < 0:
        try:
            return f"killed by signal {signal.Signals(-rc).name}"
        except ValueError:
            return f"killed by signal {-rc}"
    return f"exit code {rc}"


def expect_refused(what, args, cwd, file_label, line=None, key=None, texts=(), no_key=False, no_line=False, absent=()):
    """Run pdlee; it must exit 2 with a clean message. Returns True when all expectations hold."""
    global checks
    checks += 1
    rc, _, err = run_pdlee(args, cwd)
    ok = True

    def bad(why):
        nonlocal ok
        ok = False
        fail(what, why, err)

    if rc != 2:
        bad(f"{describe_rc(rc)}, expected 2")
    if "internal error" in err:
        bad("the message says 'internal error' (an exception escaped the input checks)")
    if re.search(r"core dumped|Segmentation fault|Aborted|terminate called", err):
        bad("crash text on stderr")
    if any(n.startswith("core") for n in os.listdir(cwd)):
        bad("a core file was written")
    if "error:" not in err:
        bad("no 'error:' in the message")
    if line is not None and f"{file_label}:{line}:" not in err:
        m = re.search(re.escape(file_label) + r":(\d+):", err)
        bad(f"expected '{file_label}:{line}:' in the message" + (f", it names line {m.group(1)}" if m else ", it names no line"))
    if no_line and not err.startswith(f"{file_label}: error:"):
        bad(f"expected the message to start with '{file_label}: error:' (no line)")
    if key is not None and f"key '{key}'" not in err:
        m = re.search(r"key '([^']*)'", err)
        bad(f"expected key '{key}' in the message" + (f", it names key '{m.group(1)}'" if m else ", it names no key"))
    if no_key and "key '" in err:
        bad("expected no key in the message")
    for t in texts:
        if t not in err:
            bad(f"expected the text {t!r} in the message")
    for t in absent:
        if t in err:
            bad(f"expected no {t!r} in the message")
    if err.count("\n") > 3:
        bad("the message is longer than a few lines")
    return ok


def read_header(path):
    line, key, texts, absent = None, None, [], []
    with open(path, encoding="utf-8") as f:
        for raw in f:
            if not raw.startswith("#"):
                break
            m = re.match(r"#\s*expect-(line|key|text|absent):\s*(.*?)\s*$", raw)
            if not m:
                continue
            kind, value = m.groups()
            if kind == "line":
                line = int(value)
            elif kind == "key":
                key = value
            elif kind == "absent":
                absent.append(value)
            else:
                texts.append(value)
    return line, key, texts, absent


def main():
    global checks
    fixtures = sorted(f for f in os.listdir(FIXTURES) if f.endswith(".yaml"))
    if len(fixtures) < 25:
        fail("fixtures", f"only {len(fixtures)} fixtures in {FIXTURES}, expected at least 25")
    with tempfile.TemporaryDirectory(prefix="pdlee-bad-inputs-") as tmp:
        cwd = os.path.join(tmp, "cwd")
        os.mkdir(cwd)
        # The good base file must itself be valid, or every fixture would prove nothing.
        checks += 1
        rc, _, err = run_pdlee(["check", GOOD], cwd)
        if rc != 0:
            fail("good/small_block.yaml", f"{describe_rc(rc)} for a valid file", err)

        for name in fixtures:
            path = os.path.join(FIXTURES, name)
            line, key, texts, absent = read_header(path)
            if not texts:
                fail(name, "the fixture has no '# expect-text:' line")
            common = dict(file_label=path, line=line, key=key, texts=texts, no_key=key is None, no_line=line is None,
                          absent=absent)
            expect_refused(f"check {name}", ["check", path], cwd, **common)
            out = os.path.join(tmp, "out", name[:-5])
            expect_refused(f"run {name}", ["run", path, "-o", out, "--no-images", "--progress", "none"], cwd, **common)

        # Files that are not there, not readable as a scenario, or truly empty (0 bytes).
        missing = os.path.join(tmp, "no_such_file.yaml")
        expect_refused("check missing file", ["check", missing], cwd, missing, texts=["cannot open"], no_key=True, no_line=True)
        expect_refused("check a folder", ["check", tmp], cwd, tmp, texts=["folder"], no_key=True, no_line=True)
        empty = os.path.join(tmp, "zero_bytes.yaml")
        open(empty, "w").close()
        expect_refused("check 0-byte file", ["check", empty], cwd, empty, texts=["empty"], no_key=True, no_line=True)
        expect_refused("run 0-byte file", ["run", empty, "-o", os.path.join(tmp, "out", "zero"), "--no-images", "--progress", "none"],
                       cwd, empty, texts=["empty"], no_key=True, no_line=True)

        # --set errors name the override instead of a line.
        def set_case(what, sets, key=None, texts=(), label=None, no_key=False, cmd="check", absent=()):
            args = [cmd, GOOD]
            if cmd == "run":
                args += ["-o", os.path.join(tmp, "out", "set"), "--no-images", "--progress", "none"]
            for s in sets:
                args += ["--set", s]
            expect_refused(f"{cmd} --set {what}", args, cwd, label or GOOD, key=key, texts=list(texts) + ["--set"],
                           no_key=no_key, absent=absent)

        set_case("target.spacing=-1", ["target.spacing=-1"], "target.spacing", ["(--set target.spacing)", "must be > 0"])
        set_case("target.spacing=-1 (run)", ["target.spacing=-1"], "target.spacing", ["(--set target.spacing)"], cmd="run")
        set_case("nonsense", ["nonsense"], "nonsense", ["expected --set key.path=value"], label="--set")
        set_case("=1", ["=1"], texts=["expected --set key.path=value"], label="--set")
        set_case("target.spcing=1mm", ["target.spcing=1mm"], "target.spcing",
                 ["(--set target.spcing)", "unknown key; did you mean 'spacing'"])
        set_case("time.end=\"2 parsecs\"", ["time.end=2 parsecs"], "time.end", ["unknown unit 'parsecs'"])
        set_case("time.end=[1", ["time.end=[1"], "time.end", ["cannot read value '[1'"])
        set_case("pd.compression=cappd", ["pd.compression=cappd"], "pd.compression", ["did you mean 'capped'"])
        set_case("list index past the end", ["target.initial_velocity.5.type=uniform"], "target.initial_velocity.5.type",
                 ["past the end", "has only 1 element"], absent=["1 elements"])
        two = "[{type: uniform, region: {type: all}}, {type: uniform, region: {type: all}}]"
        set_case("list index past the end of 2",
                 [f"target.initial_velocity={two}", "target.initial_velocity.2.type=uniform"],
                 "target.initial_velocity.2.type", ["has only 2 elements"])
        set_case("list index into an empty list", ["target.boundary=[]", "target.boundary.0.type=clamped"],
                 "target.boundary.0.type", ["past the end", "'target.boundary' is an empty list"])
        set_case("huge list index", ["target.initial_velocity.99999999999999999999999.type=uniform"],
                 "target.initial_velocity.99999999999999999999999.type", ["past the end"])
        set_case("list index into a region", ["target.initial_velocity.0.region.type=bx"],
                 "target.initial_velocity[0].region.type", ["(--set target.initial_velocity.0.region.type)", "did you mean 'box'"])
        set_case("key below a single value", ["target.initial_velocity.0.velocity.0.x=1"], "target.initial_velocity.0.velocity.0.x",
                 ["holds a single value"])
        set_case("empty path part", ["target..spacing=1 mm"], "target..spacing", ["empty part"])
        # key[i].sub, the same element as key.i.sub; malformed brackets name the accepted forms
        set_case("bracket index into a region", ["target.initial_velocity[0].region.type=bx"],
                 "target.initial_velocity[0].region.type",
                 ["(--set target.initial_velocity[0].region.type)", "did you mean 'box'"])
        set_case("bracket index past the end", ["target.initial_velocity[3].type=uniform"],
                 "target.initial_velocity[3].type", ["past the end", "has only 1 element"])
        forms = "key[i].sub or key.i.sub"
        for path, why in (("target.initial_velocity[x].type", "the list index 'x' is not a whole number"),
                          ("target.initial_velocity[].type", "the list index '' is not a whole number"),
                          ("target.initial_velocity[0.type", "an unclosed '['"),
                          ("target.initial_velocity0].type", "a ']' without its '['"),
                          ("target.initial_velocity[0]type", "'t' after ']'"),
                          ("[0].type", "'[' without a key before it")):
            set_case(path, [path + "=uniform"], path, [why, forms], label="--set " + path)
        set_case("no = after a bracket path", ["target.initial_velocity[0].type"], "target.initial_velocity[0].type",
                 ["expected --set key.path=value", forms], label="--set")

        # Valid overrides still work (the --set machinery itself, including list indices).
        for sets in (["target.spacing=2 mm"], ["target.initial_velocity.0.velocity=[0, 0, -2 m/s]"],
                     ["target.initial_velocity.0.velocity.2=-3 m/s", "time.end=1 us"],
                     ["target.initial_velocity[0].velocity[2]=-3 m/s"], ["target.initial_velocity[0].region.type=all"]):
            checks += 1
            args = ["check", GOOD]
            for s in sets:
                args += ["--set", s]
            rc, _, err = run_pdlee(args, cwd)
            if rc != 0:
                fail(f"check --set {' --set '.join(sets)}", f"{describe_rc(rc)} for a valid override", err)

    n_fix = len(fixtures)
    print(f"bad inputs: {checks} checks ({n_fix} fixtures x check/run, --set cases), {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
