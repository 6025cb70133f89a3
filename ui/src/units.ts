// Unit conversions, number formatting with units, and parsing of typed numbers.
//
// Parsing rule (decided): a decimal comma is accepted when it is the only separator, so "12,5"
// reads as 12.5 (experts on German or French keyboards type it). A value with both "," and "."
// ("1,250.5") is refused rather than guessed, and so is any thousands grouping.

export const KMH_PER_MPS = 3.6;
export const G = 9.80665;

export const kmhToMps = (v: number): number => v / KMH_PER_MPS;
export const mpsToKmh = (v: number): number => v * KMH_PER_MPS;
export const degToRad = (d: number): number => (d * Math.PI) / 180;
export const radToDeg = (r: number): number => (r * 180) / Math.PI;
export const jToKj = (j: number): number => j / 1000;
export const kjToJ = (kj: number): number => kj * 1000;

/** `x` with `digits` decimals as the CLI and the report print it (`recontour_uncertainty::stats::fixed`,
 * Rust's `{:.N}`), so that a number reads the same on screen and on paper: an exact tie goes to the
 * even digit, where `toFixed` takes it away from zero (25 of 10,000 runs, 0.25 %, read 0.3 % here
 * and 0.2 % in the report), and a value that rounds to zero has no minus sign ("-0.0" reads as a
 * direction). */
export function decimals(x: number, digits: number): string {
  let s = x.toFixed(digits);
  // `toFixed(100)` is exact: a double below 1e21 has at most 100 decimals that a tie can sit on
  // (a tie is a binary fraction with no more bits than decimals, such as 0.25 or 6.125).
  const exact = Math.abs(x).toFixed(100);
  const point = exact.indexOf('.');
  const cut = point + digits + 1;
  if (exact[cut] === '5' && /^0*$/.test(exact.slice(cut + 1))) {
    const kept = exact.slice(0, digits === 0 ? point : cut);
    if (Number(kept[kept.length - 1]) % 2 === 0) s = (x < 0 ? '-' : '') + kept;
  }
  return s.replace(/^-(0(\.0+)?)$/, '$1');
}

/** `x` with `digits` decimals ([`decimals`]) and its unit ("15.5 km/h"); an em dash for a missing value. */
export function fmt(x: number | null | undefined, digits: number, unit = ''): string {
  if (x === null || x === undefined || !Number.isFinite(x)) return '—';
  const s = decimals(x, digits);
  return unit ? `${s} ${unit}` : s;
}

/** The value as a results cell shows it: one decimal, no unit. */
export const fixed1 = (x: number | null | undefined): string => fmt(x, 1);

export interface NumberSpec {
  /** What the field is, capitalised, as in "Speed". */
  label: string;
  min: number;
  max: number;
  unit?: string;
  integer?: boolean;
  /** Empty input is allowed and gives `null`. */
  optional?: boolean;
}

export type Parsed = { ok: true; value: number | null } | { ok: false; message: string };

/** The message for a value outside the spec, e.g. "Speed must be a number between 0 and 300 km/h". */
export function rangeMessage(spec: NumberSpec): string {
  const kind = spec.integer ? 'a whole number' : 'a number';
  const unit = spec.unit ? ` ${spec.unit}` : '';
  return `${spec.label} must be ${kind} between ${spec.min} and ${spec.max}${unit}`;
}

/** Reads a typed number ("12.5", "12,5", " -3 ", "1e-3") and checks it against the spec. */
export function parseNumber(text: string, spec: NumberSpec): Parsed {
  const t = text.trim();
  if (t === '') {
    return spec.optional ? { ok: true, value: null } : { ok: false, message: `${spec.label} is required` };
  }
  let norm = t;
  if (t.includes(',')) {
    if (t.includes('.') || t.indexOf(',') !== t.lastIndexOf(',')) return { ok: false, message: rangeMessage(spec) };
    norm = t.replace(',', '.');
  }
  // Number('') and Number('0x10') are too forgiving: insist on a plain decimal literal.
  if (!/^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/.test(norm)) return { ok: false, message: rangeMessage(spec) };
  const v = Number(norm);
  if (!Number.isFinite(v) || v < spec.min || v > spec.max || (spec.integer && !Number.isInteger(v))) {
    return { ok: false, message: rangeMessage(spec) };
  }
  return { ok: true, value: v };
}

/** A number as an input shows it: no trailing noise from binary fractions (up to 6 decimals). */
export function inputText(v: number | null | undefined): string {
  if (v === null || v === undefined || !Number.isFinite(v)) return '';
  return String(Number(v.toFixed(6)));
}

/** Normalises an angle to (-180, 180] degrees. */
export function wrapDeg(d: number): number {
  let r = ((d % 360) + 360) % 360;
  if (r > 180) r -= 360;
  return r;
}
