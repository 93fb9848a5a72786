"""Where a tick's time goes, in instructions: the stage table of runtime/README.md from callgrind.

    cargo bench -p taskc-runtime --bench peer --no-run        # prints the bench binary's path
    PEER_EPISODES=1 valgrind --tool=callgrind --callgrind-out-file=peer.out \
        --toggle-collect='*Runner*step*' target/release/deps/peer-HASH --bench none
    python3 runtime/benches/profile/callgrind.py peer.out [other.out …]

`--bench none` matches no criterion benchmark, so only the bench's plain pass runs (one episode
of 2500 ticks); `--toggle-collect` counts only inside the runner's step. The stages are the tick's
never-inlined functions and their callees (inclusive counts, the references taken from their
caller `task_rows`). Instruction counts repeat whatever else the machine runs, unlike times.
"""
import re, subprocess, sys
def load(path):
    out = subprocess.run(["callgrind_annotate","--tree=caller","--inclusive=yes",path],capture_output=True,text=True).stdout
    incl = {}; callers = {}
    pending = []
    for line in out.splitlines():
        m = re.match(r"\s*([\d,]+) \([^)]*\)\s+(<|\*)\s+\S*?:(.*?) (\(\d[\d,]*x\) )?\[", line)
        if not m:
            if not line.strip(): pending = []
            continue
        n = int(m.group(1).replace(",","")); kind = m.group(2); name = m.group(3)
        if kind == "<": pending.append((name, n))
        else:
            incl[name] = incl.get(name, 0) + n
            for c, v in pending: callers[(name, c)] = callers.get((name, c), 0) + v
            pending = []
    return incl, callers
def find(d, pat):
    return sum(v for k, v in d.items() if re.search(pat, k))
def fromcaller(callers, fpat, cpat):
    return sum(v for (f, c), v in callers.items() if re.search(fpat, f) and re.search(cpat, c))
def table(path, ticks=2500):
    incl, callers = load(path)
    step = find(incl, r"Runner<R>::step(_into)?$") if find(incl, r"Runner<R>::step_into$") == 0 else find(incl, r"Runner<R>::step_into$")
    tick = find(incl, r"Controller>::tick$")
    frames = find(incl, r"::update_frames$")
    phys = fromcaller(callers, r"copy_frame_state$", r"update_frames$")
    rows = find(incl, r"::task_rows$")
    refs = sum(fromcaller(callers, p, r"::task_rows$") for p in [r"Reference>::sample$", r"Reference>::observe$"])
    proj = find(incl, r"ProjectorWorkspace::compute_prepared$")
    fill = find(incl, r"Controller>::fill_qp$")
    solve = find(incl, r"qp::Qp::solve$")
    diag = find(incl, r"Controller>::diagnostics$")
    r = {
        "kinematics, virtual robot (FK, Jacobians, frame rates)": frames - phys,
        "kinematics, physical robot (copied: the kinematic robot is the virtual one)": phys,
        "references (fn(t) tapes, adapters)": refs,
        "task states, Jacobians, F, Eq. 2.36 (task rows)": rows - refs,
        "projector": proj,
        "QP rows (H, f, C, bounds)": fill,
        "QP solve (Cholesky, active set)": solve,
        "diagnostics, q̇ = P·x, integration": tick - frames - rows - proj - fill - solve,
        "recorder (TickRecord) and loop": step - tick,
    }
    return r, step
paths = sys.argv[1:]
res = [table(p) for p in paths]
print("| stage | " + " | ".join(f"{p} (Ir/tick)" for p in paths) + " |")
print("|---|" + "---|"*len(paths))
for k in res[0][0]:
    print(f"| {k} | " + " | ".join(f"{r[k]/2500/1000:.1f} k ({100*r[k]/s:.0f} %)" for r, s in res) + " |")
print("| **Runner step, total** | " + " | ".join(f"**{s/2500/1000:.1f} k**" for r, s in res) + " |")
