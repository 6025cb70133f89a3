import { describe, expect, it } from 'vitest';
import { frameOfStep, stepAt } from './animation';

describe('animation', () => {
  it('takes each step’s contours from the last frame at or before it', () => {
    // Steps every 5 ms; frames at the contact steps 10–20 ms and a relaxation at 40 ms.
    const steps = [0.005, 0.01, 0.015, 0.02, 0.025, 0.03, 0.035, 0.04, 0.045];
    expect(frameOfStep(steps, [0.01, 0.015, 0.02, 0.04])).toEqual([-1, 0, 1, 2, 2, 2, 2, 3, 3]);
    expect(frameOfStep(steps, [])).toEqual(steps.map(() => -1));
  });
  it('finds the step shown at a time', () => {
    const steps = [0.005, 0.01, 0.015, 1.5];
    expect(stepAt(steps, 0)).toBe(0);
    expect(stepAt(steps, 0.01)).toBe(1);
    expect(stepAt(steps, 0.0149)).toBe(1);
    expect(stepAt(steps, 1.0)).toBe(2);
    expect(stepAt(steps, 9)).toBe(3);
    expect(stepAt([], 1)).toBe(0);
  });
});
