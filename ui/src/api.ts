// Every IPC call of the app, typed. Nothing else calls `invoke`.

import { Channel, invoke } from '@tauri-apps/api/core';
import type { AppInfo } from './bindings/AppInfo';
import type { Case } from './bindings/Case';
import type { CaseDetail } from './bindings/CaseDetail';
import type { CaseFields } from './bindings/CaseFields';
import type { CaseFilter } from './bindings/CaseFilter';
import type { CaseSummary } from './bindings/CaseSummary';
import type { CaseVehicle } from './bindings/CaseVehicle';
import type { DxfRequest } from './bindings/DxfRequest';
import type { DxfVehicle } from './bindings/DxfVehicle';
import type { ImpulseCheck } from './bindings/ImpulseCheck';
import type { LibraryItem } from './bindings/LibraryItem';
import type { LibraryVehicle } from './bindings/LibraryVehicle';
import type { LibraryVehicleView } from './bindings/LibraryVehicleView';
import type { PhotoImage } from './bindings/PhotoImage';
import type { Report } from './bindings/Report';
import type { Verification } from './bindings/Verification';
import type { PhotoImport } from './bindings/PhotoImport';
import type { CaseOverlay } from './bindings/CaseOverlay';
import type { Progress } from './bindings/Progress';
import type { RunView } from './bindings/RunView';
import type { UiError } from './bindings/UiError';
import type { VehicleDef } from './bindings/VehicleDef';
import type { McResult } from './bindings/McResult';
import type { FitResult } from './bindings/FitResult';
import type { StudyProgress } from './bindings/StudyProgress';
import type { StudyView } from './bindings/StudyView';
import type { Study } from './bindings/Study';

/** Any rejection as a `UiError` (the commands reject with one; anything else is a fault). */
export function toUiError(e: unknown): UiError {
  if (e && typeof e === 'object' && Array.isArray((e as UiError).messages)) return e as UiError;
  return { kind: 'internal', messages: [e instanceof Error ? e.message : String(e)] };
}

async function call<T>(cmd: string, args?: Record<string, unknown>): Promise<T> {
  try {
    return await invoke<T>(cmd, args);
  } catch (e) {
    throw toUiError(e);
  }
}

export const appInfo = () => call<AppInfo>('app_info');
export const listCases = (filter: CaseFilter) => call<CaseSummary[]>('list_cases', { filter });
export const getCase = (case_number: string) => call<CaseDetail>('get_case', { case_number });
export const createCase = (case_number: string, fields: CaseFields) => call<Case>('create_case', { case_number, fields });
export const updateCase = (case_number: string, fields: CaseFields) => call<Case>('update_case', { case_number, fields });
export const archiveCase = (case_number: string) => call<Case>('archive_case', { case_number });
export const addCaseVehicle = (case_number: string, vehicle: LibraryVehicle) =>
  call<CaseVehicle>('add_case_vehicle', { case_number, vehicle });
export const addPhoto = (case_number: string, bytes: Uint8Array, file_name: string, caption: string) =>
  call<PhotoImport>('add_photo', { case_number, bytes: Array.from(bytes), file_name, caption });
export const photoImage = (case_number: string, photo_uuid: string, max_side_px: number) =>
  call<PhotoImage>('photo_image', { case_number, photo_uuid, max_side_px });
export const photoOverlay = (case_number: string, photo_uuid: string, run_uuid: string, vehicle: string, spec_json: string, save: boolean) =>
  call<CaseOverlay>('photo_overlay', { case_number, photo_uuid, run_uuid, vehicle, spec_json, save });
export const buildReport = (case_number: string, run_uuid: string | null, paper: string, qualification: string | null) =>
  call<Report>('build_report', { case_number, run_uuid, paper, qualification });
export const verifyReport = (case_number: string, report_uuid: string) => call<Verification>('verify_report', { case_number, report_uuid });
export const saveReport = (case_number: string, report_uuid: string, path: string) => call<void>('save_report', { case_number, report_uuid, path });
export const library = (query: string) => call<LibraryItem[]>('library', { query });
export const libraryVehicle = (id: string) => call<LibraryVehicleView>('library_vehicle', { id });
export const saveUserVehicle = (vehicle: VehicleDef) => call<LibraryVehicleView>('save_user_vehicle', { vehicle });
export const importDxf = (bytes: Uint8Array, file_name: string, request: DxfRequest, save: boolean) =>
  call<DxfVehicle>('import_dxf', { bytes: Array.from(bytes), file_name, request, save });
export const checkScenario = (scenario_json: string) => call<string[]>('check_scenario', { scenario_json });
export const scenarioJson = (case_number: string, name: string, version: number | null) =>
  call<string>('scenario_json', { case_number, name, version });
export const cancelRun = () => call<void>('cancel_run');
export const getRun = (run_uuid: string) => call<RunView>('get_run', { run_uuid });
export const impulseCheck = (case_number: string, run_uuid: string) => call<ImpulseCheck>('impulse_check', { case_number, run_uuid });

export function runScenario(case_number: string, scenario_json: string, onProgress: (p: Progress) => void) {
  const on_progress = new Channel<Progress>();
  on_progress.onmessage = onProgress;
  return call<RunView>('run_scenario', { case_number, scenario_json, on_progress });
}

export function runMontecarlo(
  case_number: string,
  scenario_name: string,
  version: number,
  spec_json: string,
  samples: number,
  seed: number,
  onProgress: (p: StudyProgress) => void,
) {
  const on_progress = new Channel<StudyProgress>();
  on_progress.onmessage = onProgress;
  return call<Study<McResult>>('run_montecarlo', { case_number, scenario_name, version, spec_json, samples, seed, on_progress });
}

export function runFit(case_number: string, scenario_name: string, version: number, spec_json: string, onProgress: (p: StudyProgress) => void) {
  const on_progress = new Channel<StudyProgress>();
  on_progress.onmessage = onProgress;
  return call<Study<FitResult>>('run_fit', { case_number, scenario_name, version, spec_json, on_progress });
}

export const getStudy = (run_uuid: string) => call<StudyView>('get_study', { run_uuid });
