import { describe, expect, it } from 'vitest';
import { buildSpec, clickToPixel, pixelToShown, pointProblems, topViewToPlane } from './overlay';

describe('photo clicks', () => {
  it('maps a click to full-size pixel centres and back', () => {
    // A 4000 × 3000 photo shown at 800 × 600: a click on the centre of the shown image is the
    // centre of the photo, pixel 1999.5.
    expect(clickToPixel(400, 300, 800, 600, 4000, 3000)).toEqual([1999.5, 1499.5]);
    // The top-left corner of the image is the outer edge of pixel 0.
    expect(clickToPixel(0, 0, 800, 600, 4000, 3000)).toEqual([-0.5, -0.5]);
    const shown = pixelToShown([1234, 567], 800, 600, 4000, 3000);
    expect(clickToPixel(shown[0], shown[1], 800, 600, 4000, 3000)).toEqual([1234, 567]);
  });

  it('clamps a click past the edge into the photo', () => {
    expect(clickToPixel(900, -5, 800, 600, 4000, 3000)).toEqual([3999.5, -0.5]);
  });

  it('maps a click on the top view to plane metres, y up, and ignores the legend band', () => {
    // View of x -2.5..2.5, y -1.5..1.5 m at 100 px/m (500 × 300 px, plus a legend band), shown
    // at half size.
    const b: [[number, number], [number, number]] = [[-2.5, -1.5], [2.5, 1.5]];
    expect(topViewToPlane(125, 75, 250, 500, b, 100)).toEqual([0, 0]);
    expect(topViewToPlane(0, 0, 250, 500, b, 100)).toEqual([-2.5, 1.5]);
    expect(topViewToPlane(10, 160, 250, 500, b, 100)).toBeNull();
  });
});

describe('points document', () => {
  const pts = [0, 1, 2, 3].map((i) => ({ name: `M${i + 1}`, px: [i * 10, 5] as [number, number], x_m: i, y_m: i === 2 ? null : 0 }));

  it('lists what is missing', () => {
    expect(pointProblems(pts.slice(0, 3), { mode: 'none' })[0]).toContain('at least 4');
    expect(pointProblems(pts, { mode: 'none' })).toEqual(['Point 3 (M3): type its x and y in metres.']);
    expect(pointProblems([], { mode: 'digitised', edge_m: [[0, 0]] }).at(-1)).toContain('damaged edge');
  });

  it('builds the documented format', () => {
    const s = buildSpec('vehicle', pts, 80, 0.7, { mode: 'typed', crush_m: [0.1, 0.2, 0.3, 0.3, 0.2, 0.1] });
    expect(s.format).toBe('recontour-photo-points/1');
    expect(s.points[1]).toEqual({ name: 'M2', px: [10, 5], m: [1, 0] });
    expect(s.view.px_per_m).toBe(80);
    expect(s.crush).toEqual({ crush_m: [0.1, 0.2, 0.3, 0.3, 0.2, 0.1] });
    expect(buildSpec('ground', pts, 100, 1, { mode: 'none' }).crush).toBeNull();
  });
});
