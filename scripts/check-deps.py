#!/usr/bin/python3
"""Checks that every package the build, the tests, the figures and CI use
comes from scripts/install-deps.sh.

The development and CI machines carry hundreds of packages that a freshly
bootstrapped Debian 12 lacks (libgmock-dev was used for months without being
installed by the project). This guard therefore looks at what a build
actually opened, never at what happens to work here:

- every header in the compiler's dependency files (*.o.d, or ninja's log),
- every CMake file the configure step read and every path in CMakeCache.txt,
- every library on the link lines and every shared library the built
  programs load (ldd),
- every module (and shared library) the plot scripts' imports load in
  Debian's /usr/bin/python3,
- the tools CI runs (compilers, clang-format, cmake, python3, ...),

maps each file to its Debian package through dpkg's file lists (what
`dpkg -S` reads) and fails with the packages that neither install-deps
installs nor any of its packages pulls in (Depends and Pre-Depends,
recursively: install-deps installs without recommends), nor a bootstrapped
Debian 12 has (Essential and Priority: required, and git).

Usage:
  scripts/check-deps.py [--build DIR]... [--files LIST] [--save-used FILE] [--packages LIST]
                        [--python-scripts DIR]... [--tools] [--verbose]
  --build DIR           a build tree to scan (repeatable)
  --files LIST          a file naming used files, one path per line (a tab
                        and the reason may follow the path, as --save-used
                        writes them)
  --save-used FILE      write every used file and why it was used to FILE
                        (a build's dependency list, for --files)
  --packages LIST       the package list to check against (one per line,
                        '#' comments); default: install-deps.sh --print-packages
  --python-scripts DIR  scan the imports of DIR/*.py (repeatable)
  --tools               check the tools CI calls
Exit status: 0 every package is installed by the project, 1 some are not
(listed), 2 bad usage.
"""

import argparse
import ast
import glob
import json
import os
import re
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# The commands that .ci/run and the scripts it calls run (scripts/test.sh,
# install-deps.sh, fuzz.sh, check-format.sh, check-licences.sh, this file)
# and that the tests run (/usr/bin/python3 for figures, git for provenance).
# Shell built-ins are left out.
TOOLS = [
    "bash", "cmake", "ctest", "make", "c++", "g++", "gcc", "cc", "clang", "clang++",
    "clang-format", "/usr/bin/python3", "awk", "sha256sum", "tar", "xz", "ldd",
    "grep", "sed", "find", "sort", "nproc", "mktemp", "dpkg-query", "apt-get", "git",
    "timeout", "date", "readelf", "mv", "doxygen",
    # scripts/test-slurm.sh's one-node cluster (scripts/slurm-local.sh)
    "/usr/sbin/slurmctld", "/usr/sbin/slurmd", "/usr/sbin/munged", "munge", "sbatch", "squeue",
    "sinfo", "runuser", "hostname", "cmp", "realpath",
    # tests/browser's headless browser
    "/usr/bin/chromium", "/usr/bin/chromedriver",
]

# Modules the tools above import at run time beyond the plot scripts (the
# fuzz report in scripts/fuzz.sh, this guard).
TOOL_PYTHON_MODULES = ["json", "os", "re", "sys", "ast", "glob", "shutil", "subprocess",
                       "argparse"]


def read_list(path):
    out = []
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0].strip()
            if line:
                out.extend(line.split())
    return out


def install_deps_packages():
    script = os.path.join(HERE, "scripts", "install-deps.sh")
    text = subprocess.run(["bash", script, "--print-packages"], check=True,
                          capture_output=True, text=True).stdout
    return text.split()


class Dpkg:
    """The local dpkg database: file owners, dependencies, priorities."""

    def __init__(self, admindir="/var/lib/dpkg"):
        self.owners = {}
        for path in glob.glob(os.path.join(admindir, "info", "*.list")):
            pkg = os.path.basename(path)[:-len(".list")].split(":")[0]
            with open(path, errors="replace") as f:
                for line in f:
                    self.owners.setdefault(line.rstrip("\n"), set()).add(pkg)
        fmt = "${Package}\\t${Status}\\t${Priority}\\t${Essential}\\t${Depends}\\t${Pre-Depends}\\t${Provides}\\n"
        out = subprocess.run(["dpkg-query", "--admindir", admindir, "-W", "-f", fmt],
                             check=True, capture_output=True, text=True).stdout
        self.installed, self.depends, self.base, self.providers = set(), {}, set(), {}
        for line in out.splitlines():
            name, status, priority, essential, dep, pre, provides = (line.split("\t") + [""] * 7)[:7]
            if not status.endswith(" installed"):
                continue
            self.installed.add(name)
            self.depends[name] = self._parse(dep) + self._parse(pre)
            if essential == "yes" or priority == "required":
                self.base.add(name)
            for p in self._parse(provides):
                for alt in p:
                    self.providers.setdefault(alt, set()).add(name)

    @staticmethod
    def _parse(field):
        groups = []
        for group in field.split(","):
            alts = []
            for alt in group.split("|"):
                alt = re.sub(r"\(.*?\)|\[.*?\]|<.*?>", "", alt).strip()
                alt = alt.split(":")[0]
                if alt:
                    alts.append(alt)
            if alts:
                groups.append(alts)
        return groups

    def closure(self, roots):
        """Packages that installing `roots` installs: the roots and their
        Depends and Pre-Depends, recursively. Of alternatives and virtual
        packages, the ones installed here count (apt takes an installed one)."""
        seen, pending = set(), [r for r in roots]
        while pending:
            p = pending.pop()
            if p in seen:
                continue
            seen.add(p)
            for alts in self.depends.get(p, []):
                chosen = [a for a in alts if a in self.installed]
                for a in alts:
                    chosen += sorted(self.providers.get(a, ()))
                if not chosen:
                    continue
                if not any(c in seen for c in chosen):
                    pending.append(chosen[0])
        return seen

    def owner(self, path):
        """Packages owning path (following symlinks and /usr-merge twins)."""
        for cand in candidates(path):
            if cand in self.owners:
                # A directory is shared by many packages: only a file names one.
                if os.path.isdir(cand) and not os.path.islink(cand):
                    continue
                return self.owners[cand]
        return None


def twins(path):
    out = [path]
    for a, b in (("/usr/lib/", "/lib/"), ("/usr/bin/", "/bin/"), ("/usr/sbin/", "/sbin/"),
                 ("/usr/lib64/", "/lib64/"), ("/usr/lib32/", "/lib32/")):
        if path.startswith(a):
            out.append(b + path[len(a):])
        elif path.startswith(b):
            out.append(a + path[len(b):])
    return out


def candidates(path):
    seen, out, p = set(), [], os.path.normpath(path)
    for _ in range(16):
        for t in twins(p):
            if t not in seen:
                seen.add(t)
                out.append(t)
        if not os.path.islink(p):
            break
        target = os.readlink(p)
        p = os.path.normpath(os.path.join(os.path.dirname(p), target))
    real = os.path.realpath(path)
    for t in twins(real):
        if t not in seen:
            out.append(t)
    # A file inside a symlinked directory (/usr/include/x -> ...).
    parent = os.path.realpath(os.path.dirname(path))
    for t in twins(os.path.join(parent, os.path.basename(path))):
        if t not in seen:
            out.append(t)
    return out


def depfile_paths(text):
    text = text.replace("\\\n", " ")
    out = []
    for line in text.splitlines():
        if ":" not in line:
            continue
        _, deps = line.split(":", 1) if not re.match(r"^[A-Za-z]:", line) else ("", line)
        for tok in re.split(r"(?<!\\)\s+", deps.strip()):
            tok = tok.replace("\\ ", " ")
            if tok.startswith("/"):
                out.append(tok)
    return out


LIB_DIRS = ["/usr/lib/x86_64-linux-gnu", "/lib/x86_64-linux-gnu", "/usr/lib", "/lib"]


def scan_build(build, used):
    """Adds (path, what used it) of every file the build in `build` used."""
    def add(path, why):
        used.setdefault(os.path.normpath(path), why)

    ninja_deps = os.path.join(build, ".ninja_deps")
    if os.path.exists(ninja_deps) and shutil.which("ninja"):
        out = subprocess.run(["ninja", "-C", build, "-t", "deps"], capture_output=True,
                             text=True).stdout
        target = None
        for line in out.splitlines():
            if line and not line[0].isspace():
                target = line.split(":")[0]
            elif line.strip().startswith("/"):
                add(line.strip(), "compiling " + str(target))
    for root, _, files in os.walk(build):
        for name in files:
            full = os.path.join(root, name)
            if name.endswith(".o.d") or name == "compiler_depend.make":
                with open(full, errors="replace") as f:
                    for p in depfile_paths(f.read()):
                        add(p, "compiling " + os.path.relpath(full, build))
            elif name == "link.txt" or name == "build.ninja":
                with open(full, errors="replace") as f:
                    text = f.read()
                if name == "build.ninja":  # the link lines of a ninja build
                    text = " ".join(l.split("=", 1)[1] for l in text.splitlines()
                                    if l.strip().startswith(("LINK_LIBRARIES =", "LINK_PATH =")))
                for tok in text.split():
                        if tok.startswith("/") and os.path.isfile(tok):
                            add(tok, "linking " + os.path.relpath(root, build))
                        elif tok.startswith("-l") and len(tok) > 2:
                            lib = tok[2:]
                            for d in LIB_DIRS:
                                hit = [os.path.join(d, f"lib{lib}{e}") for e in (".so", ".a")]
                                hit = [h for h in hit if os.path.exists(h)]
                                if hit:
                                    add(hit[0], "linking " + os.path.relpath(root, build))
                                    break
            elif name == "Makefile.cmake" and os.path.basename(root) == "CMakeFiles":
                with open(full, errors="replace") as f:
                    for p in re.findall(r'"(/[^"]+)"', f.read()):
                        add(p, "configuring (CMake read it)")
            if name == "build.ninja":
                with open(full, errors="replace") as f:
                    for line in f:
                        if line.startswith("build build.ninja"):
                            for p in line.split():
                                if p.startswith("/"):
                                    add(p.replace("$:", ":"), "configuring (CMake read it)")
    cache = os.path.join(build, "CMakeCache.txt")
    if os.path.exists(cache):
        with open(cache, errors="replace") as f:
            for line in f:
                m = re.match(r"^([A-Za-z0-9_.+-]+):(FILEPATH|PATH|STRING|INTERNAL)=(/.*)$",
                             line.strip())
                # CMake records every tool it finds (CMAKE_LINKER, CMAKE_NM,
                # the compilers' llvm-ar for IPO, ...) but the build runs only
                # the compilers and the make program of the cache: the archiver
                # and linker it runs are on the link lines, scanned above.
                if m and m.group(1).startswith("CMAKE_") and m.group(1) not in (
                        "CMAKE_CXX_COMPILER", "CMAKE_C_COMPILER", "CMAKE_MAKE_PROGRAM"):
                    continue
                if m:
                    for p in m.group(3).split(";"):
                        if os.path.exists(p) and not os.path.isdir(p):
                            add(p, "CMakeCache.txt " + m.group(1))
    # The shared libraries the built programs load.
    for root, _, files in os.walk(build):
        for name in files:
            full = os.path.join(root, name)
            if not os.access(full, os.X_OK) and not name.endswith(".so"):
                continue
            try:
                with open(full, "rb") as f:
                    if f.read(4) != b"\x7fELF":
                        continue
            except OSError:
                continue
            res = subprocess.run(["ldd", full], capture_output=True, text=True)
            for line in res.stdout.splitlines():
                m = re.search(r"=>\s*(/\S+)", line) or re.match(r"\s*(/\S+)", line)
                if m:
                    add(m.group(1), "loaded by " + os.path.relpath(full, build))


def scan_python(dirs, extra_modules, used):
    """Imports every module the scripts in dirs import, in /usr/bin/python3,
    and adds the files and shared libraries that loaded."""
    modules, local = set(extra_modules), set()
    for d in dirs:
        for script in sorted(glob.glob(os.path.join(d, "*.py"))):
            local.add(os.path.splitext(os.path.basename(script))[0])
            with open(script) as f:
                tree = ast.parse(f.read(), script)
            for node in ast.walk(tree):
                if isinstance(node, ast.Import):
                    modules.update(a.name for a in node.names)
                elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                    modules.add(node.module)
                    # from pkg import sub: sub may be a module of its own.
                    modules.update(f"{node.module}.{a.name}" for a in node.names)
    modules = sorted(m for m in modules if m.split(".")[0] not in local)
    probe = r"""
import importlib, json, sys
# What the interpreter loaded before the probe (site.py, .pth hooks of
# whatever happens to be installed) is not what the scripts need.
startup = {id(v) for v in sys.modules.values()}
sys.path[:] = [p for p in sys.path if p not in ("", ".")]
try:
    import matplotlib
    matplotlib.use("Agg")
except ImportError:
    pass
failed = []
for m in sys.argv[1:]:
    try:
        importlib.import_module(m)
    except ImportError:
        top = m.rsplit(".", 1)[0]
        if top == m:
            failed.append(m)
files = [getattr(v, "__file__", None) for v in list(sys.modules.values()) if id(v) not in startup]
with open("/proc/self/maps") as f:
    files += [l.split()[-1] for l in f if l.split()[-1].startswith("/")]
print(json.dumps({"files": sorted({f for f in files if f}), "failed": failed}))
"""
    if not os.path.exists("/usr/bin/python3"):
        return ["/usr/bin/python3 is missing (package python3)"]
    res = subprocess.run(["/usr/bin/python3", "-c", probe] + modules, capture_output=True,
                         text=True, env={"PATH": "/usr/bin:/bin", "MPLBACKEND": "Agg",
                                         "HOME": os.environ.get("HOME", "/root")})
    if res.returncode != 0:
        return ["the import probe failed: " + res.stderr.strip().splitlines()[-1]]
    report = json.loads(res.stdout)
    for p in report["files"]:
        used.setdefault(os.path.normpath(p), "python3 imports")
    return [f"python3 module '{m}' is not importable in /usr/bin/python3" for m in report["failed"]]


def scan_tools(used):
    problems = []
    for tool in TOOLS:
        path = tool if tool.startswith("/") else shutil.which(tool)
        if not path or not os.path.exists(path):
            problems.append(f"tool '{tool}' is not on PATH")
            continue
        used.setdefault(os.path.normpath(path), f"tool '{tool}'")
    return problems


def main(argv):
    ap = argparse.ArgumentParser(add_help=True, usage=__doc__.split("Usage:")[1].split("Exit")[0])
    ap.add_argument("--build", action="append", default=[])
    ap.add_argument("--files")
    ap.add_argument("--save-used")
    ap.add_argument("--packages")
    ap.add_argument("--python-scripts", action="append", default=[])
    ap.add_argument("--tools", action="store_true")
    ap.add_argument("--verbose", action="store_true")
    try:
        args = ap.parse_args(argv)
    except SystemExit:
        return 2
    for b in args.build:
        if not os.path.isdir(b):
            print(f"check-deps: build tree '{b}' is not a directory", file=sys.stderr)
            return 2
    packages = read_list(args.packages) if args.packages else install_deps_packages()
    dpkg = Dpkg()
    unknown = [p for p in packages if p not in dpkg.installed]
    if unknown:
        print("check-deps: packages of the list that are not installed here: " +
              " ".join(unknown) + " (run scripts/install-deps.sh)", file=sys.stderr)
        return 1
    allowed = dpkg.closure(packages) | dpkg.closure(dpkg.base | {"git"})

    used, problems = {}, []
    for b in args.build:
        scan_build(os.path.abspath(b), used)
    if args.files:
        with open(args.files) as f:
            for line in f:
                path, _, why = line.rstrip("\n").partition("\t")
                if path.strip():
                    used.setdefault(os.path.normpath(path.strip()),
                                    why or "listed in " + args.files)
    if args.python_scripts or args.tools:
        problems += scan_python(args.python_scripts,
                                TOOL_PYTHON_MODULES if args.tools else [], used)
    if args.tools:
        problems += scan_tools(used)

    if args.save_used:
        with open(args.save_used, "w") as f:
            for path, why in sorted(used.items()):
                f.write(f"{path}\t{why}\n")

    own = [HERE] + [os.path.abspath(b) for b in args.build]
    deps_prefix = os.environ.get("MOBMAN_DEPS_PREFIX", "/opt/mobman-deps")
    own.append(os.path.abspath(deps_prefix))  # Ceres, built by install-deps
    missing, unowned = {}, {}
    for path, why in sorted(used.items()):
        if any(path == o or path.startswith(o + os.sep) for o in own):
            continue
        if path.startswith(("/proc/", "/dev/", "/tmp/", "/sys/")):
            continue
        owners = dpkg.owner(path)
        if owners is None:
            if os.path.exists(path):
                unowned.setdefault(path, why)
            continue
        if not owners & allowed:
            missing.setdefault(sorted(owners)[0], []).append((path, why))
        elif args.verbose:
            print(f"  {path}: {' '.join(sorted(owners))}")
    status = 0
    if missing:
        status = 1
        print("check-deps: packages the build or CI used that scripts/install-deps.sh neither "
              "installs nor pulls in:", file=sys.stderr)
        for pkg, uses in sorted(missing.items()):
            path, why = uses[0]
            more = f" and {len(uses) - 1} more file(s)" if len(uses) > 1 else ""
            print(f"  {pkg}: {path} ({why}){more}", file=sys.stderr)
        print("check-deps: add them to the packages of scripts/install-deps.sh", file=sys.stderr)
    if unowned:
        status = 1
        print("check-deps: files the build or CI used that no Debian package installed "
              "(installed by hand?):", file=sys.stderr)
        for path, why in sorted(unowned.items())[:20]:
            print(f"  {path} ({why})", file=sys.stderr)
    for p in problems:
        status = 1
        print("check-deps: " + p, file=sys.stderr)
    if status == 0:
        print(f"check-deps: {len(used)} files used, all from the project, its Ceres build or "
              f"the {len(packages)} packages of install-deps and what they pull in")
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
