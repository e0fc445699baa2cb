#!/usr/bin/env python3
"""The performance page's plot from the benchmarks' JSON (one object per line, as
test/bench/run_benchmarks.sh writes build/bench/results.jsonl):

  python3 test/bench/perf_page.py build/bench/results.jsonl test/bench/performance.png

Left: the control path's latency distribution (bench_control_path: imu written -> the
actuator_command answering it, estimator + LQR + supervisor split or composed, with and without
real-time settings), one curve per deployment. Right: the closed loop's real-time factor per
deployment (bench_sim_lockstep: the stack on stick_hit in one process, in a container beside the
simulator, every component its own process). Draws with gnuplot (pngcairo); prints the figures
it plotted.
"""
import json
import os
import subprocess
import sys
import tempfile


def load(path):
    found = {}
    with open(path) as f:
        for n, line in enumerate(f, 1):
            line = line.strip()
            if not line.startswith("{"):
                continue
            try:
                obj = json.loads(line)
            except json.JSONDecodeError as e:
                sys.exit(f"{path}:{n}: not JSON: {e}")
            if "benchmark" in obj:
                found[obj["benchmark"]] = obj
    return found


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: perf_page.py RESULTS.jsonl OUT.png")
    results, out = sys.argv[1], sys.argv[2]
    b = load(results)
    for need in ("control_path", "sim"):
        if need not in b:
            sys.exit(f"{results}: no '{need}' benchmark (run bench_control_path and "
                     "bench_sim_lockstep first)")
    cp, sim = b["control_path"], b["sim"]
    tmp = tempfile.mkdtemp(prefix="perf-page-")
    curves = []
    for key, title in (("split", "split"), ("split_realtime", "split, SCHED_FIFO"),
                       ("composed", "composed"), ("composed_realtime", "composed, SCHED_FIFO")):
        h = (cp.get(key) or {}).get("control_path")
        if not h or not h.get("bins_us"):
            continue
        data = os.path.join(tmp, key + ".dat")
        with open(data, "w") as f:
            for lo, count in h["bins_us"]:
                if lo < 1000:  # the 25 us bins; the tail is in the title's figures
                    f.write(f"{lo + 12.5} {100.0 * count / h['n']}\n")
        curves.append((data, f"{title}: p50 {h['p50_us']:.0f}, p99 {h['p99_us']:.0f}, "
                             f"p99.9 {h['p999_us']:.0f}, max {h['max_us']:.0f} us"))
        print(f"control path {key}: {json.dumps({k: h[k] for k in h if k != 'bins_us'})}")
    rtf = []
    stack = sim.get("stack_stick_hit", {})
    for key, title in (("single_process", "one process"),
                       ("container_and_simulator", "container + simulator"),
                       ("every_component_a_process", "every component a process")):
        r = (stack.get(key) or {}).get("real_time_factor")
        if r is not None:
            rtf.append((title, r))
            print(f"real-time factor {key}: {r}")
    rtf_data = os.path.join(tmp, "rtf.dat")
    with open(rtf_data, "w") as f:
        for i, (title, r) in enumerate(rtf):
            f.write(f'{i} {r} "{title}"\n')
    seconds = cp.get("seconds_each", 0)
    gp = os.path.join(tmp, "page.gp")
    with open(gp, "w") as f:
        f.write(f"""set terminal pngcairo size 1400,560 font ",10" noenhanced
set output '{out}'
set multiplot layout 1,2 title "Ascento stack on this machine ({cp.get('kernel', '')})"
set title "control path: imu written -> actuator_command back, 1 kHz real time, {seconds:.0f} s each"
set xlabel "latency [us] (25 us bins; tail beyond 1 ms in the legend's figures)"
set ylabel "share of steps [%]"
set logscale y
set yrange [0.001:100]
set key top right font ",9"
set grid
""")
        f.write("plot " + ", ".join(
            f"'{d}' using 1:2 with linespoints title '{t}'" for d, t in curves) + "\n")
        f.write(f"""unset logscale y
set autoscale y
set yrange [0:*]
set title "closed loop in lockstep: stack_stick_hit, real-time factor per deployment"
set xlabel ""
set ylabel "sim seconds per wall second"
set style fill solid 0.6
set boxwidth 0.6
set xtics rotate by -15
unset key
plot '{rtf_data}' using 1:2:xtic(3) with boxes, '' using 1:2:(sprintf("%.2f", $2)) with labels offset 0,1
unset multiplot
""")
    subprocess.run(["gnuplot", gp], check=True)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
