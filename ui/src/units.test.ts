import { describe, expect, it } from 'vitest';
import { decimals, degToRad, fixed1, fmt, inputText, jToKj, kjToJ, kmhToMps, mpsToKmh, parseNumber, radToDeg, wrapDeg } from './units';

const speed = { label: 'Speed', min: 0, max: 300, unit: 'km/h' };

describe('conversions', () => {
  it('km/h and m/s', () => {
    expect(kmhToMps(36)).toBeCloseTo(10, 12);
    expect(mpsToKmh(13.8889)).toBeCloseTo(50.00004, 4);
    expect(kmhToMps(mpsToKmh(7.3))).toBeCloseTo(7.3, 12);
  });
  it('degrees and radians', () => {
    expect(degToRad(180)).toBeCloseTo(Math.PI, 12);
    expect(radToDeg(Math.PI / 2)).toBeCloseTo(90, 12);
  });
  it('joules and kilojoules', () => {
    expect(jToKj(97000)).toBe(97);
    expect(kjToJ(1.5)).toBe(1500);
  });
  it('wraps angles to (-180, 180]', () => {
    expect(wrapDeg(190)).toBeCloseTo(-170, 12);
    expect(wrapDeg(-180)).toBeCloseTo(180, 12);
    expect(wrapDeg(720 + 45)).toBeCloseTo(45, 12);
  });
});

describe('formatting', () => {
  it('shows the unit and the decimals', () => {
    expect(fmt(15.46, 1, 'km/h')).toBe('15.5 km/h');
    expect(fmt(97000 / 1000, 2, 'kJ')).toBe('97.00 kJ');
    expect(fmt(null, 1, 'm')).toBe('—');
    expect(fmt(NaN, 1)).toBe('—');
    // An exact tie goes to the even digit, as the CLI and the report print it.
    expect(fixed1(12.25)).toBe('12.2');
    expect(fixed1(12.35)).toBe('12.3'); // 12.35 is 12.3499999999999996… as a double
    expect(fixed1(3)).toBe('3.0');
    expect(fixed1(-0.04)).toBe('0.0');
    expect(fmt(-0.0004, 3)).toBe('0.000');
    expect(fixed1(-0.06)).toBe('-0.1');
  });
  it('rounds as the CLI and the report do (the cases of stats::tests::numbers_round_as_the_app_rounds_them)', () => {
    const cases: [number, number, string][] = [
      [0.25, 1, '0.2'],
      [0.75, 1, '0.8'],
      [-0.25, 1, '-0.2'],
      [6.25, 1, '6.2'],
      [2.5, 0, '2'],
      [3.5, 0, '4'],
      [0.125, 2, '0.12'],
      [0.05, 1, '0.1'],
      [1.005, 2, '1.00'],
      [-0.04, 1, '0.0'],
      [-0, 2, '0.00'],
      [12.345678, 3, '12.346'],
    ];
    for (const [x, d, t] of cases) expect(decimals(x, d), `${x} to ${d}`).toBe(t);
    expect(decimals(100 * (25 / 10000), 1)).toBe('0.2');
    // Just above and below a tie, toFixed's own rounding.
    expect(decimals(6.250000000000001, 1)).toBe('6.3');
    expect(decimals(6.249999999999999, 1)).toBe('6.2');
  });
  it('input text drops binary noise', () => {
    expect(inputText(0.1 + 0.2)).toBe('0.3');
    expect(inputText(-2.0599999999999996)).toBe('-2.06');
    expect(inputText(null)).toBe('');
  });
});

describe('parseNumber', () => {
  it('reads plain and decimal-comma numbers', () => {
    expect(parseNumber('12.5', speed)).toEqual({ ok: true, value: 12.5 });
    expect(parseNumber(' 12,5 ', speed)).toEqual({ ok: true, value: 12.5 });
    expect(parseNumber('1e2', speed)).toEqual({ ok: true, value: 100 });
    expect(parseNumber('.5', speed)).toEqual({ ok: true, value: 0.5 });
  });
  it('refuses ambiguous or malformed text with the range message', () => {
    const msg = 'Speed must be a number between 0 and 300 km/h';
    for (const t of ['1,250.5', '1,2,3', 'abc', '12 km/h', '0x10', '--1', 'Infinity']) {
      expect(parseNumber(t, speed)).toEqual({ ok: false, message: msg });
    }
  });
  it('checks the range, inclusive', () => {
    expect(parseNumber('300', speed).ok).toBe(true);
    expect(parseNumber('0', speed).ok).toBe(true);
    expect(parseNumber('300.01', speed)).toEqual({ ok: false, message: 'Speed must be a number between 0 and 300 km/h' });
    expect(parseNumber('-1', speed).ok).toBe(false);
  });
  it('empty: required or null', () => {
    expect(parseNumber('', speed)).toEqual({ ok: false, message: 'Speed is required' });
    expect(parseNumber('  ', { ...speed, optional: true })).toEqual({ ok: true, value: null });
  });
  it('integers', () => {
    const n = { label: 'Nodes', min: 8, max: 2000, integer: true };
    expect(parseNumber('50', n)).toEqual({ ok: true, value: 50 });
    expect(parseNumber('50.5', n)).toEqual({ ok: false, message: 'Nodes must be a whole number between 8 and 2000' });
  });
});
