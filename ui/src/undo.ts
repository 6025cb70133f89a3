// Undo/redo over immutable states. A new state clears the redo list; states equal to the present
// (a no-op edit) are not recorded; at most `limit` past states are kept.

export interface Undo<T> {
  past: T[];
  present: T;
  future: T[];
  limit: number;
}

export function undoOf<T>(present: T, limit = 200): Undo<T> {
  return { past: [], present, future: [], limit };
}

const sameJson = (a: unknown, b: unknown) => a === b || JSON.stringify(a) === JSON.stringify(b);

export function push<T>(u: Undo<T>, next: T, equal: (a: T, b: T) => boolean = sameJson): Undo<T> {
  if (equal(u.present, next)) return u;
  const past = [...u.past, u.present];
  if (past.length > u.limit) past.splice(0, past.length - u.limit);
  return { past, present: next, future: [], limit: u.limit };
}

export function undo<T>(u: Undo<T>): Undo<T> {
  if (u.past.length === 0) return u;
  const present = u.past[u.past.length - 1];
  return { past: u.past.slice(0, -1), present, future: [u.present, ...u.future], limit: u.limit };
}

export function redo<T>(u: Undo<T>): Undo<T> {
  if (u.future.length === 0) return u;
  const [present, ...future] = u.future;
  return { past: [...u.past, u.present], present, future, limit: u.limit };
}

export const canUndo = <T>(u: Undo<T>) => u.past.length > 0;
export const canRedo = <T>(u: Undo<T>) => u.future.length > 0;
