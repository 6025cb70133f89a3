// Row editors of the Uncertainty tab's specs: the Monte Carlo parameters (quantity, distribution and
// its numbers) and the fit's unknowns (quantity, bounds, start), over the spec's JSON text, which
// the tab shows below them and which stays the one source of truth (see specEditor.ts).

import { useState } from 'preact/hooks';
import { NumField } from './common';
import {
  KIND_KEYS,
  type Kind,
  type Parameter,
  type Quantity,
  type Unknown,
  newParameter,
  newUnknown,
  parameterAt,
  parseSpec,
  specText,
  withAdded,
  withKind,
  withRow,
  withValue,
} from './specEditor';

const ANY = { min: -1e12, max: 1e12 };
const KEY_LABEL: Record<string, string> = { sd: 'sd', mean: 'mean', mode: 'mode', min: 'min', max: 'max' };

function QuantityCell({ path, label, known }: { path: string; label?: string; known?: Quantity }) {
  return (
    <td>
      {label ?? known?.label ?? path}
      {known?.unit ? ` (${known.unit})` : ''}
      <div class="mono small hint">{path}</div>
    </td>
  );
}

/** A list of the quantities not in the rows yet; choosing one adds its row. */
function AddQuantity({ id, prompt, free, disabled, onAdd }: { id: string; prompt: string; free: Quantity[]; disabled: boolean; onAdd: (q: Quantity) => void }) {
  return (
    <select
      id={id}
      value=""
      disabled={disabled || free.length === 0}
      onChange={(e) => {
        const q = free.find((x) => x.path === e.currentTarget.value);
        if (q) onAdd(q);
      }}
    >
      <option value="">{prompt}</option>
      {free.map((q) => (
        <option value={q.path}>{q.label}</option>
      ))}
    </select>
  );
}

/** The Monte Carlo parameters as rows; `text` is the spec's JSON, `onText` gets the edited JSON. */
export function ParameterRows({ text, onText, offered, disabled }: { text: string; onText: (t: string) => void; offered: Quantity[]; disabled: boolean }) {
  const [pointer, setPointer] = useState('');
  const parsed = parseSpec(text, 'parameters');
  if (!parsed.ok) return <p class="field-error" id="mc-rows-error">{parsed.message}</p>;
  const spec = parsed.spec;
  const rows = (Array.isArray(spec.parameters) ? spec.parameters : []) as Parameter[];
  const known = (path: string) => offered.find((q) => q.path === path);
  const put = (i: number, row: Parameter | null) => onText(specText(withRow(spec, 'parameters', i, row)));
  const free = offered.filter((q) => !rows.some((r) => r.path === q.path));
  return (
    <div>
      <table class="grid" id="mc-params">
        <thead>
          <tr>
            <th>Varied quantity</th>
            <th>Distribution</th>
            <th>Numbers</th>
            <th />
          </tr>
        </thead>
        <tbody>
          {rows.map((r, i) => {
            const q = known(r.path);
            const d = r.distribution ?? { kind: 'normal' };
            return (
              <tr data-path={r.path} key={`${i}:${r.path}`}>
                <QuantityCell path={r.path} label={r.label} known={q} />
                <td>
                  <select
                    class="mc-kind"
                    value={d.kind}
                    disabled={disabled}
                    onChange={(e) => put(i, { ...r, distribution: withKind(d, e.currentTarget.value as Kind, q?.value ?? null) })}
                  >
                    <option value="normal">normal</option>
                    <option value="uniform">uniform</option>
                    <option value="triangular">triangular</option>
                  </select>
                </td>
                <td>
                  <div class="row-fields">
                  {(KIND_KEYS[d.kind] ?? KIND_KEYS.normal).map(({ key, required }) => (
                    <NumField
                      name={key}
                      label={KEY_LABEL[key]}
                      value={d[key] ?? null}
                      disabled={disabled}
                      placeholder={required ? undefined : key === 'mean' || key === 'mode' ? 'scenario' : 'none'}
                      spec={{ label: `The ${KEY_LABEL[key]}`, ...(key === 'sd' ? { min: 0, max: ANY.max } : ANY), optional: !required }}
                      onCommit={(v) => put(i, { ...r, distribution: withValue(d, key, v) })}
                    />
                  ))}
                  </div>
                </td>
                <td>
                  <button class="mc-remove" title="Stop varying it" disabled={disabled} onClick={() => put(i, null)}>
                    ×
                  </button>
                </td>
              </tr>
            );
          })}
        </tbody>
      </table>
      <p class="hint small">An empty mean or mode takes the scenario's value; empty bounds leave the normal unbounded.</p>
      <div class="toolbar">
        <AddQuantity
          id="mc-add"
          prompt="Vary another quantity…"
          free={free}
          disabled={disabled}
          onAdd={(q) => onText(specText(withAdded(spec, 'parameters', newParameter(q))))}
        />
        <input
          id="mc-pointer"
          type="text"
          class="mono"
          placeholder="or a JSON Pointer, e.g. /vehicles/0/vehicle/mass_kg"
          value={pointer}
          disabled={disabled}
          onInput={(e) => setPointer(e.currentTarget.value)}
        />
        <button
          id="mc-pointer-add"
          disabled={disabled || !pointer.startsWith('/')}
          onClick={() => {
            onText(specText(withAdded(spec, 'parameters', parameterAt(pointer.trim()))));
            setPointer('');
          }}
        >
          Add
        </button>
      </div>
    </div>
  );
}

/** The fit's unknowns as rows over the spec's JSON `text`. */
export function UnknownRows({ text, onText, offered, disabled }: { text: string; onText: (t: string) => void; offered: Quantity[]; disabled: boolean }) {
  const parsed = parseSpec(text, 'unknowns');
  if (!parsed.ok) return <p class="field-error" id="fit-rows-error">{parsed.message}</p>;
  const spec = parsed.spec;
  const rows = (Array.isArray(spec.unknowns) ? spec.unknowns : []) as Unknown[];
  const put = (i: number, row: Unknown | null) => onText(specText(withRow(spec, 'unknowns', i, row)));
  const free = offered.filter((q) => !rows.some((r) => r.path === q.path));
  const field = (r: Unknown, i: number, key: 'min' | 'max' | 'start', required: boolean) => (
    <NumField
      name={key}
      label={key}
      value={r[key] ?? null}
      disabled={disabled}
      placeholder={required ? undefined : 'scenario'}
      spec={{ label: `The ${key}`, ...ANY, optional: !required }}
      onCommit={(v) => {
        const next: Unknown = { ...r };
        if (v === null) delete next[key];
        else next[key] = v;
        put(i, next);
      }}
    />
  );
  return (
    <div>
      <table class="grid" id="fit-unknown-rows">
        <thead>
          <tr>
            <th>Unknown</th>
            <th>Bounds and start</th>
            <th />
          </tr>
        </thead>
        <tbody>
          {rows.map((r, i) => (
            <tr data-path={r.path} key={`${i}:${r.path}`}>
              <QuantityCell path={r.path} label={r.label} known={offered.find((q) => q.path === r.path)} />
              <td>
                <div class="row-fields">
                  {field(r, i, 'min', true)}
                  {field(r, i, 'max', true)}
                  {field(r, i, 'start', false)}
                </div>
              </td>
              <td>
                <button class="fit-remove" title="Keep it as the scenario has it" disabled={disabled} onClick={() => put(i, null)}>
                  ×
                </button>
              </td>
            </tr>
          ))}
        </tbody>
      </table>
      <p class="hint small">An empty start takes the scenario's value.</p>
      <div class="toolbar">
        <AddQuantity
          id="fit-add"
          prompt="Fit another quantity…"
          free={free}
          disabled={disabled}
          onAdd={(q) => onText(specText(withAdded(spec, 'unknowns', newUnknown(q))))}
        />
      </div>
    </div>
  );
}
