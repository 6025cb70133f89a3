// Pure helpers of the Results tab's animation: it plays the whole run, step by step, from the
// start through the impact to rest, while the contours come from the history's frames, which
// exist only for the steps whose shape changed (contact and relaxation). Tested with Vitest.

/** For each step time, the index of the last frame at or before it, or -1 before the first frame
 * (the contours are then the undeformed ones). Both lists are ascending; a frame's time is the
 * time of the step it was recorded in, the same number. */
export function frameOfStep(stepTimes: number[], frameTimes: number[]): number[] {
  const out: number[] = [];
  let f = -1;
  for (const t of stepTimes) {
    while (f + 1 < frameTimes.length && frameTimes[f + 1] <= t) f++;
    out.push(f);
  }
  return out;
}

/** The last step at or before time `t` (0 before the first), by bisection of the ascending step times. */
export function stepAt(stepTimes: number[], t: number): number {
  let [lo, hi] = [0, stepTimes.length - 1];
  if (hi < 0 || t < stepTimes[0]) return 0;
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (stepTimes[mid] <= t) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}
