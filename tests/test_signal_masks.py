"""The ending signals reach flexcms' handler only: every thread of a run other than the main one
(the threads MPI starts) holds them for the whole run, so that a signal sent while PETSc starts is
never taken by a thread that would run PETSc's handler (exit 59, temporary files left) or end the
run before flexcms' handler is installed. Read from /proc/<pid>/task/*/status (SigBlk) at many
moments of a serial run; the main thread holds none of them once the run is under way."""
import os
import signal
import subprocess
import sys
import time

import flexcms_run as fr

ENDING = [signal.SIGTERM, signal.SIGINT, signal.SIGHUP, signal.SIGQUIT, signal.SIGUSR1, signal.SIGUSR2, signal.SIGALRM, signal.SIGXCPU]
MASK = sum(1 << (int(s) - 1) for s in ENDING)


def masks(pid):
    out = {}
    try:
        tasks = os.listdir(f"/proc/{pid}/task")
    except OSError:
        return out
    for t in tasks:
        try:
            with open(f"/proc/{pid}/task/{t}/status") as f:
                for line in f:
                    if line.startswith("SigBlk:"):
                        out[int(t)] = int(line.split()[1], 16)
        except OSError:
            pass
    return out


def main():
    if not os.path.isdir("/proc/self/task"):
        print("skipped: no /proc/<pid>/task on this system")
        return
    work = os.getcwd()
    args = fr.bar_cb()
    args[args.index("-cms_nmodes") + 1] = 40  # a run of about a second: many moments sampled
    cmd = [fr.executable(), *args, "-output", os.path.join(work, "signal_masks.h5"), "-cms_progress", "0"]
    p = subprocess.Popen([str(a) for a in cmd], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=fr.mpi_env(1))
    seen, bad, main_held = 0, [], []
    while p.poll() is None:
        m = masks(p.pid)
        for tid, blk in m.items():
            if tid == p.pid:
                continue
            seen += 1
            if blk & MASK != MASK:
                bad.append((tid, hex(blk)))
        if len(m) > 1 and p.pid in m and m[p.pid] & MASK:
            main_held.append(hex(m[p.pid]))
        time.sleep(0.002)
    err = p.stderr.read().decode(errors="replace")
    if os.path.exists("signal_masks.h5"):
        os.remove("signal_masks.h5")
    assert p.returncode == 0, f"flexcms failed ({p.returncode}):\n{err}"
    print(f"samples of threads other than the main one: {seen}; without every ending signal held: {len(bad)}")
    assert seen > 0, "no thread besides the main one was seen: nothing was checked"
    assert not bad, f"threads that can take an ending signal: {sorted(set(bad))[:5]}"
    # the main thread holds them only while PETSc starts (a short window; allow a few samples)
    print(f"samples of the main thread holding ending signals while other threads existed: {len(main_held)}")
    assert len(main_held) < max(5, seen // 4), f"the main thread keeps the ending signals held: {main_held[:5]}"
    print("ok: only the main thread takes the ending signals")


if __name__ == "__main__":
    sys.exit(main())
