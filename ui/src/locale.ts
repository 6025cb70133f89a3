// Under the POSIX locale (LANG unset or `C`, as on many servers and CI machines) WebKitGTK reports
// `navigator.language` as "C", which `Intl` rejects; uPlot formats with it when its module loads,
// so the whole UI would fail to start. This module is imported first and gives `Intl` a tag it
// accepts. Numbers in Recontour are always formatted with a decimal point (see units.ts), so
// nothing the expert reads depends on it.
function usable(tag: string): boolean {
  try {
    new Intl.NumberFormat(tag);
    return true;
  } catch {
    return false;
  }
}

if (typeof navigator !== 'undefined' && !usable(navigator.language)) {
  Object.defineProperty(navigator, 'language', { get: () => 'en-US', configurable: true });
  Object.defineProperty(navigator, 'languages', { get: () => ['en-US'], configurable: true });
}

export {};
