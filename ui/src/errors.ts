// The one general error box: any part of the app reports a failed call here.

import { toUiError } from './api';
import type { UiError } from './bindings/UiError';

let sink: (e: UiError | null) => void = () => {};

export function setErrorSink(f: (e: UiError | null) => void) {
  sink = f;
}

export function showError(e: unknown) {
  sink(toUiError(e));
}

export function clearError() {
  sink(null);
}

/** Runs an async action, reporting its failure; resolves to undefined on failure. */
export async function attempt<T>(f: () => Promise<T>): Promise<T | undefined> {
  try {
    const r = await f();
    return r;
  } catch (e) {
    showError(e);
    return undefined;
  }
}
