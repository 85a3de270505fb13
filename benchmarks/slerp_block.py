"""SLERP's block size: 1,000,000 interpolations cut into blocks of each size, vs 16,384.

Run: ``python benchmarks/slerp_block.py``. Prints milliseconds and the ratio to
the block size the code uses, all measured in this one run; no asserts.
"""

from __future__ import annotations

import numpy as np
from timing import best

from arms_animation.core import quaternion as quat

N = 1_000_000
SIZES = (1024, 4096, 16384, 65536, 262144, N)


def main() -> None:
    rng = np.random.default_rng(0)
    q0, q1 = (quat.normalize(rng.normal(size=(N, 4))) for _ in range(2))
    t = rng.random(N)
    chosen, times = quat._BLOCK, {}
    try:
        for size in SIZES * 2:  # twice round, keeping the best: a busy machine wanders
            quat._BLOCK = size
            times[size] = min(times.get(size, np.inf), best(lambda: quat.slerp(q0, q1, t), 5))
    finally:
        quat._BLOCK = chosen
    for size in SIZES:
        print(f"block {size:>9,}: {times[size] * 1e3:7.1f} ms  {times[size] / times[chosen]:.2f}x")


if __name__ == "__main__":
    main()
