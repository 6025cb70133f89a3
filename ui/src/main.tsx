import './locale'; // first: see locale.ts
import { render } from 'preact';
import { App } from './App';
import './style.css';
import 'uplot/dist/uPlot.min.css';

render(<App />, document.getElementById('root')!);
