import { useEffect, useRef } from 'preact/hooks';
import uPlot from 'uplot';

export interface Series {
  label: string;
  values: number[];
  color: string;
  dash?: number[];
}

/** A uPlot time plot: x is time in seconds, y in `yLabel` (which carries the unit). */
export function TimePlot({ title, t, series, yLabel, id }: { title: string; t: number[]; series: Series[]; yLabel: string; id?: string }) {
  const el = useRef<HTMLDivElement>(null);
  useEffect(() => {
    const host = el.current;
    if (!host) return;
    const width = Math.max(320, host.clientWidth || 560);
    const u = new uPlot(
      {
        title,
        width,
        height: 220,
        scales: { x: { time: false } },
        axes: [{ label: 't (s)' }, { label: yLabel, size: 60 }],
        series: [
          { label: 't (s)', value: (_u, v) => (v == null ? '—' : v.toFixed(3)) },
          ...series.map((s) => ({ label: s.label, stroke: s.color, width: 1.5, dash: s.dash, value: (_u: uPlot, v: number | null) => (v == null ? '—' : v.toFixed(2)) })),
        ],
        legend: { live: true },
      },
      [t, ...series.map((s) => s.values)],
      host,
    );
    return () => u.destroy();
  }, [t, series, title, yLabel]);
  return <div class="plot" id={id} ref={el} />;
}
