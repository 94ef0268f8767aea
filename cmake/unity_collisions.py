#!/usr/bin/env python3
# Finds the sources that cannot share a unity batch (cmake/unity.cmake, EHSTEER_UNITY_SKIP):
#   cmake -S . -B build-unity -G Ninja -DCMAKE_BUILD_TYPE=Release   # unity on (no launcher)
#   cmake --build build-unity --target <any, so generated sources and PCHs exist>   (optional)
#   python3 cmake/unity_collisions.py build-unity [target...]
# For each target it compiles all of the target's unity-batched sources as ONE translation unit
# (-fsyntax-only, the target's own flags) and drops, one at a time, the first file that errors,
# until the rest compiles; so any batching of the rest is safe. Prints "EXCL <target> <file>"
# for each file to add to EHSTEER_UNITY_SKIP. Approximate: a source generated at build time
# (web_assets.cc) must exist, and it costs about a syntax-only compile of every source.
import json, os, re, shlex, subprocess, sys
bd = os.path.abspath(sys.argv[1])
src = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
cc = json.load(open(f"{bd}/compile_commands.json"))
bytarget = {}
for e in cc:
    f = e["file"]
    m = re.search(r"CMakeFiles/([^/]+)\.dir/Unity/unity_\d+_cxx\.cxx$", f)
    if not m: continue
    bytarget.setdefault(m.group(1), []).append(e)
excluded = {}
for tgt, entries in sorted(bytarget.items()):
    if len(sys.argv) > 2 and tgt not in sys.argv[2:]:
        continue  # only the targets named after the build directory
    srcs = []
    for e in sorted(entries, key=lambda e: int(re.search(r"unity_(\d+)_", e["file"]).group(1))):
        srcs += re.findall(r'#include "([^"]+)"', open(e["file"]).read())
    cmd = shlex.split(e["command"])
    # drop -o X and -c file
    out = []; skip = False
    for a in cmd:
        if skip: skip = False; continue
        if a in ("-o", "-MF", "-MT", "-MQ"): skip = True; continue
        if a in ("-c", "-MD") or a == e["file"]: continue
        out.append(a)
    excl = []
    while True:
        tu = os.path.join(bd, f"unity-check-{tgt}.cc")
        open(tu, "w").write("".join(f'#include "{s}"\n' for s in srcs if s not in excl))
        r = subprocess.run(out + ["-fsyntax-only", "-fmax-errors=0", "-w", tu], cwd=e["directory"], capture_output=True, text=True)
        bad = []
        for line in r.stderr.splitlines():
            m = re.match(r"(/[^:]+\.cc):\d+:\d+: error: (.*)", line)
            if m and m.group(1) in srcs and m.group(1) not in excl and m.group(1) not in bad:
                bad.append(m.group(1)); print(tgt, os.path.relpath(m.group(1), src), "|", m.group(2)[:110], flush=True)
        if r.returncode == 0: break
        if not bad:
            print(tgt, "UNATTRIBUTED", r.stderr[:2000]); break
        excl.append(bad[0])  # exclude one at a time: the first erroring file
    excluded[tgt] = excl
json.dump(excluded, open(os.path.join(bd, "unity-check-excluded.json"), "w"), indent=1)
for t, x in excluded.items():
    for f in x: print("EXCL", t, os.path.relpath(f, src))
