"""What the CLI tests share: check(), which prints each check and stops at the first failure."""
import sys

count = 0  # checks passed so far


def check(cond, what, detail=""):
    global count
    if not cond:
        print(f"FAIL: {what}" + (f" ({detail})" if detail else ""), flush=True)
        sys.exit(1)
    count += 1
    print(f"ok: {what}", flush=True)
