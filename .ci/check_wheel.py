"""Checks that a built wheel installs on manylinux2014 (glibc 2.17) systems: its tag says so and
its extension needs no newer glibc symbol version (the check auditwheel makes, without needing
auditwheel). Usage: python .ci/check_wheel.py dist/arnold_ccpp-*.whl"""

import re
import subprocess
import sys
import tempfile
import zipfile

MAX_GLIBC = (2, 17)


def main(path: str) -> int:
    with zipfile.ZipFile(path) as zf:
        wheel = next(n for n in zf.namelist() if n.endswith(".dist-info/WHEEL"))
        tags = [line.split(":", 1)[1].strip() for line in zf.read(wheel).decode().splitlines()
                if line.startswith("Tag:")]  # fmt: skip
        libs = [n for n in zf.namelist() if n.endswith(".so")]
        with tempfile.TemporaryDirectory() as tmp:
            needed: set[tuple[int, ...]] = set()
            for lib in libs:
                f = zf.extract(lib, tmp)
                syms = subprocess.run(["objdump", "-T", f], check=True, capture_output=True,
                                      text=True).stdout  # fmt: skip
                needed |= {
                    tuple(map(int, v.split("."))) for v in re.findall(r"GLIBC_([\d.]+)", syms)
                }
                debug = subprocess.run(["readelf", "-S", f], check=True, capture_output=True,
                                       text=True).stdout  # fmt: skip
                if ".debug_info" in debug or ".symtab" in debug:
                    print(f"{lib}: not stripped")
                    return 1
    newest = max(needed, default=(0,))
    print(f"tags: {tags}; extension modules: {libs}; newest glibc symbol: "
          f"{'.'.join(map(str, newest))}")  # fmt: skip
    ok = any("manylinux_2_17" in t or "manylinux2014" in t for t in tags) and newest <= MAX_GLIBC
    if not ok:
        print(f"{path}: not a manylinux2014 wheel (need tag manylinux_2_17 and glibc <= 2.17)")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
