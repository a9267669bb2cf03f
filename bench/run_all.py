"""``make bench``: one table, every figure beside its baseline measured in the same run.

The machine is noisy (2 cores): read the ratios.  Sections: dynamics core (bench_dynamics),
fast mode (bench_fast_mode), the node in real time (bench_node), the calibration
(bench_calibration).
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_calibration
import bench_dynamics
import bench_fast_mode
import bench_node


def main() -> None:
    rows = [*bench_dynamics.summary_rows(), *bench_fast_mode.summary_rows()]
    rows += bench_calibration.summary_rows()
    rows += [
        (r.name, r.value, r.unit, r.baseline_name, r.baseline, r.target) for r in bench_node.rows()
    ]
    header = f"{'figure':<44} {'value':>9} {'unit':<7} {'baseline':<38} {'value':>9} {'ratio':>6}  target"
    print(header)
    print("-" * len(header))
    for name, value, unit, baseline_name, baseline, target in rows:
        ratio = value / baseline if baseline else float("nan")
        print(
            f"{name:<44} {value:>9.3g} {unit:<7} {baseline_name:<38} {baseline:>9.3g} {ratio:>6.2f}  {target}"
        )


if __name__ == "__main__":
    main()
