// Small form pieces shared by the screens.

import type { ComponentChildren } from 'preact';
import { useEffect, useState } from 'preact/hooks';
import type { CaseDetail } from './bindings/CaseDetail';
import { inputText, parseNumber, type NumberSpec } from './units';

interface NumFieldProps {
  value: number | null;
  spec: NumberSpec;
  onCommit: (v: number | null) => void;
  name?: string;
  id?: string;
  label?: string;
  placeholder?: string;
  disabled?: boolean;
}

/** A typed number input: commits on change or Enter, shows the range message next to it. */
export function NumField({ value, spec, onCommit, name, id, label, placeholder, disabled }: NumFieldProps) {
  const [text, setText] = useState(inputText(value));
  const [err, setErr] = useState<string | null>(null);
  useEffect(() => {
    setText(inputText(value));
    setErr(null);
  }, [value]);
  const commit = (t: string) => {
    const r = parseNumber(t, spec);
    if (!r.ok) {
      setErr(r.message);
      return;
    }
    setErr(null);
    if (r.value !== value) onCommit(r.value);
    else setText(inputText(value));
  };
  return (
    <label class="field">
      {label !== '' && (
        <span class="lbl">
          {label ?? spec.label}
          {spec.unit ? ` (${spec.unit})` : ''}
        </span>
      )}
      <input
        type="text"
        inputMode="decimal"
        id={id}
        name={name}
        value={text}
        placeholder={placeholder}
        disabled={disabled}
        class={err ? 'invalid' : undefined}
        onInput={(e) => setText(e.currentTarget.value)}
        onChange={(e) => commit(e.currentTarget.value)}
        onKeyDown={(e) => {
          if (e.key === 'Enter') commit(e.currentTarget.value);
        }}
      />
      {err && <span class="field-error">{err}</span>}
    </label>
  );
}

interface TextFieldProps {
  id?: string;
  name?: string;
  label: string;
  value: string;
  onInput: (v: string) => void;
  error?: string | null;
  placeholder?: string;
  multiline?: boolean;
  disabled?: boolean;
}

export function TextField({ id, name, label, value, onInput, error, placeholder, multiline, disabled }: TextFieldProps) {
  return (
    <label class={multiline ? 'field wide' : 'field'}>
      <span class="lbl">{label}</span>
      {multiline ? (
        <textarea id={id} name={name} value={value} rows={3} disabled={disabled} onInput={(e) => onInput(e.currentTarget.value)} />
      ) : (
        <input
          type="text"
          id={id}
          name={name}
          value={value}
          placeholder={placeholder}
          disabled={disabled}
          class={error ? 'invalid' : undefined}
          onInput={(e) => onInput(e.currentTarget.value)}
        />
      )}
      {error && <span class="field-error">{error}</span>}
    </label>
  );
}

export function Section({ title, children, actions }: { title: string; children: ComponentChildren; actions?: ComponentChildren }) {
  return (
    <section class="panel">
      <header class="panel-head">
        <h3>{title}</h3>
        {actions && <div class="actions">{actions}</div>}
      </header>
      {children}
    </section>
  );
}

/** A file's bytes, read in the window. */
export async function fileBytes(f: File): Promise<Uint8Array> {
  return new Uint8Array(await f.arrayBuffer());
}

/**
 * The write buttons of an archived case are disabled, with this as their tooltip: the store
 * refuses every change to such a case, and a button that can only fail should not be offered.
 */
export function readOnly(d: CaseDetail): { locked: boolean; why: string | undefined } {
  const locked = d.case.status === 'archived';
  return { locked, why: locked ? 'The case is archived and read-only: reopen it first (Overview, Reopen…)' : undefined };
}

export const STATUS_LABEL: Record<string, string> = {
  open: 'Open',
  in_progress: 'In progress',
  closed: 'Closed',
  archived: 'Archived',
};

/** `YYYY-MM-DD` that is a real date. */
export function isIsoDate(s: string): boolean {
  if (!/^\d{4}-\d{2}-\d{2}$/.test(s)) return false;
  const d = new Date(s + 'T00:00:00Z');
  return !Number.isNaN(d.getTime()) && d.toISOString().slice(0, 10) === s;
}

/** A timestamp as a short local-independent text (the stored UTC text, trimmed). */
export const shortTime = (t: string) => t.replace('T', ' ').replace(/\.\d+/, '').replace(/Z$/, ' UTC');
