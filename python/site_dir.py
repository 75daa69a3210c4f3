"""Prints the interpreter's site-packages directory relative to an install prefix (argv[1]).

Used by python/CMakeLists.txt. When the interpreter's own platlib lies under the prefix
(Debian's python3 with prefix /usr/local: /usr/local/lib/python3.X/dist-packages), that path
is used, so that an install to the prefix is importable without PYTHONPATH; otherwise the
standard posix_prefix layout under the prefix (lib/python3.X/site-packages).
"""

import os
import sys
import sysconfig


def main() -> None:
    prefix = os.path.abspath(sys.argv[1])
    platlib = sysconfig.get_path("platlib")
    if os.path.commonpath([platlib, prefix]) == prefix:
        print(os.path.relpath(platlib, prefix))
        return
    scheme = "posix_prefix" if os.name == "posix" else "nt"
    path = sysconfig.get_path("platlib", scheme, vars={"base": prefix, "platbase": prefix})
    print(os.path.relpath(path, prefix))


if __name__ == "__main__":
    main()
