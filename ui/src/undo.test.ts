import { describe, expect, it } from 'vitest';
import { canRedo, canUndo, push, redo, undo, undoOf } from './undo';

describe('undo stack', () => {
  it('undoes and redoes in order', () => {
    let u = undoOf({ x: 0 });
    u = push(u, { x: 1 });
    u = push(u, { x: 2 });
    expect(u.present).toEqual({ x: 2 });
    u = undo(u);
    expect(u.present).toEqual({ x: 1 });
    u = undo(u);
    expect(u.present).toEqual({ x: 0 });
    expect(canUndo(u)).toBe(false);
    expect(undo(u)).toBe(u);
    u = redo(u);
    u = redo(u);
    expect(u.present).toEqual({ x: 2 });
    expect(canRedo(u)).toBe(false);
    expect(redo(u)).toBe(u);
  });
  it('a new edit clears redo', () => {
    let u = push(push(undoOf(0), 1), 2);
    u = undo(u);
    expect(canRedo(u)).toBe(true);
    u = push(u, 5);
    expect(canRedo(u)).toBe(false);
    expect(u.past).toEqual([0, 1]);
  });
  it('no-op edits are not recorded', () => {
    const u = push(undoOf({ a: [1, 2] }), { a: [1, 2] });
    expect(u.past.length).toBe(0);
    const v = push(undoOf(1), 1.0000001, (a, b) => Math.abs(a - b) < 1e-3);
    expect(v.past.length).toBe(0);
  });
  it('keeps at most `limit` past states', () => {
    let u = undoOf(0, 3);
    for (let i = 1; i <= 10; i++) u = push(u, i);
    expect(u.past).toEqual([7, 8, 9]);
    u = undo(undo(undo(u)));
    expect(u.present).toBe(7);
    expect(canUndo(u)).toBe(false);
  });
  it('does not mutate earlier states', () => {
    const a = undoOf(1);
    const b = push(a, 2);
    undo(b);
    expect(a.past).toEqual([]);
    expect(b.present).toBe(2);
    expect(b.past).toEqual([1]);
  });
});
