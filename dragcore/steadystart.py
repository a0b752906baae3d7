"""Where a long run's drag history reaches its steady state: the rule, on the window means and
block SEs of dragcore.steady (numpy only, as that module). Apart from dragcore.steady because the
drag runs import that one and this one reads finished runs only."""
import math

import numpy as np

from dragcore.steady import is_steady, steady_mean, window_trend

# where a long run's steady state starts: the first start a (from STEADY_FROM_D, on a grid of
# STEADY_STEP_D) at which two consecutive windows of STEADY_WIDTH_D, [a, a + w] and [a + w, a + 2w],
# agree (their means differ by no more than STEADY_SE_K combined block SEs, so that a steady
# history passes about 95 % of the time, not 68 % as at one SE, and by no more than STEADY_AGREE
# of their mean) and the rest of the run from a passes is_steady. One chance agreement during a
# slow relaxation is caught by the last condition: the whole remainder must not trend.
STEADY_FROM_D, STEADY_STEP_D, STEADY_WIDTH_D, STEADY_AGREE, STEADY_SE_K = 0.4, 0.2, 1.0, 0.05, 2.0
SHORTEST_D = STEADY_FROM_D + 2 * STEADY_WIDTH_D     # the shortest run the rule reads one pair of


def steady_start(x, F, weights, D, from_D=STEADY_FROM_D, step_D=STEADY_STEP_D, width_D=STEADY_WIDTH_D,
                 agree=STEADY_AGREE, se_k=STEADY_SE_K):
    """(start in D or NaN, mean from there to the end, its block SE, [one dict per candidate start:
    a_D, the two windows' means and SEs, their difference over the mean, the combined SE over the
    mean, agree, the remainder's trend and t, steady]). NaN start: no steady state within the run."""
    x = np.asarray(x, float)
    end_D = float(x.max()) / D
    pairs, start = [], math.nan
    k = 0
    while True:
        a = from_D + k * step_D
        k += 1
        if a + 2 * width_D > end_D * (1 + 1e-9):
            break
        m1, s1, _ = steady_mean(x, F, weights, [a * D, (a + width_D) * D])
        m2, s2, _ = steady_mean(x, F, weights, [(a + width_D) * D, (a + 2 * width_D) * D])
        mid = 0.5 * (m1 + m2)
        diff, comb = (m2 - m1) / mid, math.hypot(s1, s2) / abs(mid)
        ok = abs(diff) <= se_k * comb and abs(diff) <= agree
        tr, t = window_trend(x, F, weights, [a * D, end_D * D])
        st = is_steady(tr, t)
        pairs.append({"a_D": round(a, 6), "mean_1": m1, "se_1": s1, "mean_2": m2, "se_2": s2, "diff_rel": diff,
                      "combined_se_rel": comb, "agree": bool(ok), "rest_trend": tr, "rest_t": t, "rest_steady": bool(st)})
        if ok and st and math.isnan(start):
            start = a
    if math.isnan(start):
        return start, math.nan, math.nan, pairs
    mean, se, _ = steady_mean(x, F, weights, [start * D, end_D * D])
    return start, mean, se, pairs
