import { useEffect, useState } from 'preact/hooks';
import { appInfo } from './api';
import type { AppInfo } from './bindings/AppInfo';
import type { UiError } from './bindings/UiError';
import { CaseList } from './CaseList';
import { CasePage } from './CasePage';
import { clearError, setErrorSink } from './errors';
import { LibraryScreen } from './Library';

type Route = { screen: 'cases' } | { screen: 'case'; number: string } | { screen: 'library' };

export function App() {
  const [route, setRoute] = useState<Route>({ screen: 'cases' });
  const [error, setError] = useState<UiError | null>(null);
  const [ready, setReady] = useState(false);
  const [info, setInfo] = useState<AppInfo | null>(null);

  useEffect(() => {
    setErrorSink(setError);
    appInfo().then(setInfo, () => {});
  }, []);

  // A User Timing mark once the case list is on screen and answers clicks: the end of a cold
  // start, which the end-to-end test times from the app's process start.
  useEffect(() => {
    if (ready) performance.mark('app-ready');
  }, [ready]);

  const go = (r: Route) => {
    clearError();
    setRoute(r);
  };

  return (
    <div class="app">
      <header class="topbar">
        <span class="brand">Recontour</span>
        <nav>
          <button id="nav-cases" class={route.screen !== 'library' ? 'active' : ''} onClick={() => go({ screen: 'cases' })}>
            Cases
          </button>
          <button id="nav-library" class={route.screen === 'library' ? 'active' : ''} onClick={() => go({ screen: 'library' })}>
            Vehicle library
          </button>
        </nav>
        <span class="info" title={info?.database_path}>
          {info ? `v${info.version} · engine ${info.engine_version}` : ''}
          {ready && (
            <span id="app-ready" class="ready">
              {' '}
              · ready
            </span>
          )}
        </span>
      </header>
      {error && (
        <div id="error" class="error" role="alert">
          <button class="close" onClick={() => setError(null)} title="Dismiss">
            ×
          </button>
          <strong>{error.kind === 'input' ? 'Please check:' : error.kind === 'cancelled' ? 'Cancelled:' : 'Error:'}</strong>
          <ul>
            {error.messages.map((m, i) => (
              <li key={i}>{m}</li>
            ))}
          </ul>
        </div>
      )}
      <main>
        {route.screen === 'cases' && <CaseList onOpen={(n) => go({ screen: 'case', number: n })} onLoaded={() => setReady(true)} />}
        {route.screen === 'case' && <CasePage key={route.number} number={route.number} onBack={() => go({ screen: 'cases' })} />}
        {route.screen === 'library' && <LibraryScreen />}
      </main>
    </div>
  );
}
