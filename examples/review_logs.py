"""Review two run logs side by side: metrics recomputed from what the logs hold.

    python examples/review_logs.py LOG_A.rrd LOG_B.rrd
"""

from __future__ import annotations

import sys

from subsim_ctrl.review import review, review_text


def main(log_a: str, log_b: str) -> dict:
    print(review_text(log_a, log_b))
    return review(log_a, log_b)


if __name__ == "__main__":
    main(*sys.argv[1:3])
