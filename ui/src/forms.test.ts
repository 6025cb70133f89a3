import { describe, expect, it } from 'vitest';
import { caseFieldErrors, emptyFields } from './CaseList';
import { isIsoDate } from './common';
import { sourceOf } from './Library';

describe('case form checks', () => {
  it('dates are real YYYY-MM-DD dates', () => {
    expect(isIsoDate('2024-02-29')).toBe(true);
    expect(isIsoDate('2023-02-29')).toBe(false);
    expect(isIsoDate('2024-13-01')).toBe(false);
    expect(isIsoDate('17.03.2024')).toBe(false);
    expect(isIsoDate('2024-3-17')).toBe(false);
  });
  it('number and title are required; the date is checked', () => {
    expect(caseFieldErrors('', emptyFields())).toEqual({ number: 'Case number is required', title: 'Title is required' });
    expect(caseFieldErrors(' 12', { ...emptyFields(), title: 'x' }).number).toBe('Case number must not start or end with a space');
    expect(caseFieldErrors('12', { ...emptyFields(), title: 'x', accident_date: '2024-02-30' })).toEqual({
      accident_date: 'Accident date must be a date as YYYY-MM-DD, e.g. 2024-03-17',
    });
    expect(caseFieldErrors(null, { ...emptyFields(), title: 'x', accident_date: '2024-02-29' })).toEqual({});
  });
});

describe('sourceOf', () => {
  const src = { mass_kg: 'scale ticket', stiffness: 'class default', 'stiffness.front': 'barrier test', dimensions: 'brochure' };
  it('takes the own key, then the group', () => {
    expect(sourceOf(src, 'mass_kg')).toEqual(['mass_kg', 'scale ticket']);
    expect(sourceOf(src, 'stiffness.front.a_n_per_m')).toEqual(['stiffness.front', 'barrier test']);
    expect(sourceOf(src, 'stiffness.rear.b_n_per_m2')).toEqual(['stiffness', 'class default']);
    expect(sourceOf(src, 'wheelbase_m')).toEqual(['dimensions', 'brochure']);
    expect(sourceOf(src, 'yaw_inertia_kgm2')).toBeNull();
  });
});
