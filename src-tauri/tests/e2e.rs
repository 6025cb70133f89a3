//! End-to-end tests of the built app in its real window: tauri-driver drives WebKitWebDriver,
//! which drives the app's WebKitGTK webview, under Xvfb. `scripts/e2e.sh` builds the app and the
//! `recontour` command and runs these (`--ignored`): they need a display and the built binaries.
//!
//! The test walks through what an expert does and saves a screenshot of every main screen under
//! `target/e2e-screens/`, failing when one is blank.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use fantoccini::actions::{InputSource, MOUSE_BUTTON_LEFT, MouseActions, PointerAction};
use fantoccini::{Client, ClientBuilder, Locator, elements::Element};
use serde_json::{Value, json};

type E = Box<dyn std::error::Error>;

fn env_path(key: &str) -> PathBuf {
    PathBuf::from(std::env::var_os(key).unwrap_or_else(|| panic!("{key} is not set; run scripts/e2e.sh")))
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// tauri-driver, killed when the test ends.
struct Driver(Child);

impl Drop for Driver {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn start_driver(db: &Path, port: u16) -> Driver {
    let child = Command::new(std::env::var("TAURI_DRIVER").unwrap_or_else(|_| "tauri-driver".into()))
        .args(["--port", &port.to_string(), "--native-port", &(port + 1).to_string()])
        .args(["--native-driver", "/usr/bin/WebKitWebDriver"])
        // The app tauri-driver starts inherits this environment: its own database.
        .env("RECONTOUR_DB", db)
        .env("RECONTOUR_ACTOR", "e2e")
        .stdout(Stdio::null())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("tauri-driver (cargo install tauri-driver --locked)");
    let until = Instant::now() + Duration::from_secs(20);
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(Instant::now() < until, "tauri-driver did not listen on port {port}");
        std::thread::sleep(Duration::from_millis(100));
    }
    Driver(child)
}

async fn connect(app: &Path, port: u16) -> Result<Client, E> {
    let mut caps = serde_json::Map::new();
    caps.insert("tauri:options".into(), json!({ "application": app }));
    Ok(ClientBuilder::native().capabilities(caps).connect(&format!("http://127.0.0.1:{port}")).await?)
}

async fn find(c: &Client, css: &str) -> Result<Element, E> {
    Ok(c.wait().at_most(Duration::from_secs(20)).for_element(Locator::Css(css)).await?)
}

/// Scrolls the element into the middle of its scrolling panel, as a user would, and clicks it.
async fn click(c: &Client, css: &str) -> Result<(), E> {
    let e = find(c, css).await?;
    c.execute("arguments[0].scrollIntoView({block: 'center'});", vec![serde_json::to_value(&e)?]).await?;
    e.click().await?;
    Ok(())
}

/// Replaces an input's text and commits it the way a user does: select what is there, type over
/// it, press Enter. (WebDriver's clear does not reach the UI's state, a user never does that.)
async fn type_into(c: &Client, css: &str, text: &str) -> Result<(), E> {
    let e = find(c, css).await?;
    c.execute("arguments[0].focus(); arguments[0].select();", vec![serde_json::to_value(&e)?]).await?;
    e.send_keys(&format!("{text}\u{E007}")).await?;
    Ok(())
}

/// Chooses an option of a `<select>`: WebKitWebDriver cannot click the options of a closed
/// list, so the value is set and the change event a user's choice fires is sent.
async fn choose(c: &Client, css: &str, value: &str) -> Result<(), E> {
    let e = find(c, css).await?;
    let ok = c
        .execute(
            "const s = arguments[0]; if (![...s.options].some(o => o.value === arguments[1])) return false; \
             s.value = arguments[1]; s.dispatchEvent(new Event('change', { bubbles: true })); return true;",
            vec![serde_json::to_value(&e)?, json!(value)],
        )
        .await?;
    if ok != json!(true) {
        return Err(format!("{css} has no option '{value}'").into());
    }
    Ok(())
}

async fn wait_for<F, Fut>(what: &str, mut f: F) -> Result<(), E>
where
    F: FnMut() -> Fut,
    Fut: std::future::Future<Output = Result<bool, E>>,
{
    let until = Instant::now() + Duration::from_secs(30);
    loop {
        if f().await.unwrap_or(false) {
            return Ok(());
        }
        if Instant::now() > until {
            return Err(format!("timed out waiting for {what}").into());
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

/// Clicks `button` from inside the page and returns the milliseconds to two frames: the first
/// that shows a new results table (the run's results on screen), and the first after the Results
/// tab's label has changed too (the case read again, its runs list up to date). Timed with
/// `performance.now()` in the page: timed from here, WebDriver's round trips and the 100 ms steps
/// of [`wait_for`]'s polling were in the figure (a demo run read 186–330 ms).
async fn run_and_time(c: &Client, button: &str) -> Result<(f64, f64), E> {
    let script = r#"
        const button = document.querySelector(arguments[0]);
        const table = () => document.querySelector('#results-table');
        const label = () => document.querySelector('#tab-results')?.textContent;
        const [tableBefore, labelBefore] = [table(), label()];
        return new Promise((resolve, reject) => {
            const t0 = performance.now();
            let shown = null;
            button.click();
            const tick = () => {
                const now = performance.now();
                const fresh = table() !== null && table() !== tableBefore;
                if (fresh && shown === null) shown = now - t0;
                if (fresh && label() !== labelBefore) {
                    resolve([shown, now - t0]);
                } else if (now - t0 > 30000) {
                    reject(new Error('no new results within 30 s'));
                } else {
                    requestAnimationFrame(tick);
                }
            };
            requestAnimationFrame(tick);
        });"#;
    let v = c.execute(script, vec![button.into()]).await?;
    match (v[0].as_f64(), v[1].as_f64()) {
        (Some(shown), Some(settled)) => Ok((shown, settled)),
        _ => Err(format!("the page's timing was {v}").into()),
    }
}

/// Moves the Results tab's animation to its last step and checks that it is the history's last.
async fn animation_to_end(c: &Client) -> Result<(), E> {
    let slider = find(c, "#anim-slider").await?;
    c.execute(
        "arguments[0].value = arguments[0].max; arguments[0].dispatchEvent(new Event('input', { bubbles: true }));",
        vec![serde_json::to_value(&slider)?],
    )
    .await?;
    let label = find(c, "#anim-step").await?.text().await?;
    let last = slider.prop("max").await?.unwrap_or_default().parse::<usize>()? + 1;
    assert!(label.starts_with(&format!("step {last} / {last}")), "the animation's last step reads {label:?}");
    Ok(())
}

/// Saves the screen as `target/e2e-screens/<name>.png` and fails if it is blank: fewer than 8
/// distinct colours, or nearly every pixel one colour. The X display is captured with ImageMagick's
/// `import`, because WebKitWebDriver's own screenshot command never returns under Xvfb here.
async fn screenshot(c: &Client, name: &str) -> Result<(), E> {
    // Let the last change paint.
    c.execute("return new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))", vec![]).await?;
    let dir = repo().join("target/e2e-screens");
    std::fs::create_dir_all(&dir)?;
    let file = dir.join(format!("{name}.png"));
    let status = Command::new("import").args(["-window", "root"]).arg(&file).status()?;
    assert!(status.success(), "import could not capture the screen for {name}");
    let img = image::open(&file)?.to_rgb8();
    let mut counts = std::collections::HashMap::new();
    for p in img.pixels() {
        *counts.entry(p.0).or_insert(0usize) += 1;
    }
    let total = (img.width() * img.height()) as usize;
    let top = counts.values().copied().max().unwrap_or(0);
    assert!(
        counts.len() >= 8 && (top as f64) < 0.98 * total as f64,
        "screenshot {name} is blank: {} colours, the commonest covers {:.1} %",
        counts.len(),
        100.0 * top as f64 / total as f64
    );
    Ok(())
}

async fn attr(c: &Client, css: &str, name: &str) -> Result<String, E> {
    Ok(find(c, css).await?.attr(name).await?.unwrap_or_default())
}

/// The scenario the test types into the scene, as a file for `recontour simulate`.
fn typed_scenario() -> Value {
    json!({
        "format": "recontour-scenario/1",
        "name": "scene",
        "environment": { "road_friction": 0.7 },
        "vehicles": [
            { "id": "golf", "library": "vw-golf-2012",
              "position": { "x_m": 0.0, "y_m": 0.0, "heading_deg": 0.0 },
              "velocity": { "speed_kmh": 50.0 } },
            { "id": "passat", "library": "vw-passat-2015",
              "position": { "x_m": 5.2, "y_m": 0.8, "heading_deg": 180.0 },
              "velocity": { "speed_kmh": 40.0 } }
        ]
    })
}

fn simulate_with_cli(scenario: &Value, dir: &Path) -> Value {
    let input = dir.join("scenario.json");
    let out = dir.join("result.json");
    std::fs::write(&input, serde_json::to_string_pretty(scenario).expect("json")).expect("write");
    let status = Command::new(env_path("RECONTOUR_CLI"))
        .args(["simulate"])
        .arg(&input)
        .arg("--out")
        .arg(&out)
        .stdout(Stdio::null())
        .status()
        .expect("recontour");
    assert!(status.success(), "recontour simulate failed");
    serde_json::from_str(&std::fs::read_to_string(out).expect("result")).expect("result json")
}

#[tokio::test(flavor = "current_thread")]
#[ignore = "needs the built app, tauri-driver and a display: run scripts/e2e.sh"]
async fn an_expert_sets_up_runs_and_reads_a_case() -> Result<(), E> {
    let app = env_path("RECONTOUR_E2E_APP");
    let tmp = tempfile::tempdir()?;
    let db = tmp.path().join("e2e.sqlite");
    // Another port (and the next one for WebKitWebDriver) when 4444 is taken.
    let port: u16 = std::env::var("RECONTOUR_E2E_PORT").ok().and_then(|p| p.parse().ok()).unwrap_or(4444);
    let _driver = start_driver(&db, port);

    // First start: a fresh database, the demo case already there.
    let started = Instant::now();
    let c = connect(&app, port).await?;
    let result = async {
        find(&c, "#app-ready").await?;
        cold_start(&c, &app, started).await?;
        walk(&c, tmp.path()).await
    }
    .await;
    if result.is_err() {
        // What the window showed, for the failure report.
        let _ = screenshot(&c, "zz-failure").await;
        if let Ok(html) = c.source().await {
            let _ = std::fs::write(repo().join("target/e2e-screens/zz-failure.html"), html);
        }
    }
    c.close().await?;
    result
}

/// Prints the cold start from the app's process start to the page's `app-ready` mark (the case
/// list on screen), with its phases, and the time from asking WebDriver for a session, which adds
/// tauri-driver's and WebKitWebDriver's own start-up. Both ends are read where they happened, not
/// when this test's polling saw them: the process start from `/proc` (10 ms ticks), the page's
/// times from its Performance API.
async fn cold_start(c: &Client, app: &Path, asked: Instant) -> Result<(), E> {
    let asked_ago_s = asked.elapsed().as_secs_f64();
    // The page sets the mark in an effect after the render that shows `#app-ready`, so a
    // script can run between the two (it did once in 40 runs): wait for the mark itself.
    wait_for("the page's app-ready mark", || async {
        Ok(c.execute("return performance.getEntriesByName('app-ready').length > 0;", vec![]).await?.as_bool()
            == Some(true))
    })
    .await?;
    let page = c
        .execute(
            "const n = performance.getEntriesByType('navigation')[0]; \
             const r = performance.getEntriesByName('app-ready')[0]; \
             return [performance.timeOrigin + performance.now(), performance.timeOrigin, \
                     n ? n.domContentLoadedEventEnd : -1, r ? r.startTime : -1];",
            vec![],
        )
        .await?;
    let [now_ms, origin_ms, loaded_ms, ready_ms]: [f64; 4] = serde_json::from_value(page)?;
    if ready_ms < 0.0 {
        return Err("the page has no app-ready mark".into());
    }
    let start_ms = now_ms - 1e3 * process_age_s(app)?;
    let s = |ms: f64| ms / 1e3;
    println!(
        "cold start to an interactive case list: {:.2} s from the app's process start \
         (page navigation began at {:.2} s, its DOM loaded at {:.2} s); {:.2} s from asking WebDriver for a session",
        s(origin_ms + ready_ms - start_ms),
        s(origin_ms - start_ms),
        s(origin_ms + loaded_ms - start_ms),
        asked_ago_s - s(now_ms - origin_ms - ready_ms),
    );
    Ok(())
}

/// How long ago the (only) running process of the binary `app` started, from `/proc`.
fn process_age_s(app: &Path) -> Result<f64, E> {
    let app = app.canonicalize()?;
    let pid = std::fs::read_dir("/proc")?
        .filter_map(|e| e.ok()?.file_name().to_str()?.parse::<u32>().ok())
        .find(|pid| std::fs::read_link(format!("/proc/{pid}/exe")).is_ok_and(|exe| exe == app))
        .ok_or("the app's process is not in /proc")?;
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat"))?;
    let uptime = std::fs::read_to_string("/proc/uptime")?;
    // Fields after the command name in parentheses: the start time is field 22, the 20th here.
    let ticks: f64 =
        stat.rsplit_once(')').ok_or("/proc stat")?.1.split_whitespace().nth(19).ok_or("/proc stat")?.parse()?;
    let hz: f64 = String::from_utf8(Command::new("getconf").arg("CLK_TCK").output()?.stdout)?.trim().parse()?;
    let up_s: f64 = uptime.split_whitespace().next().ok_or("/proc/uptime")?.parse()?;
    Ok(up_s - ticks / hz)
}

async fn walk(c: &Client, tmp: &Path) -> Result<(), E> {
    let demo = r#"tr[data-case="DEMO-2019-001"]"#;
    find(c, demo).await?;
    screenshot(c, "01-case-list").await?;

    // The demo case: its run is there; play the animation.
    click(c, &format!("{demo} td")).await?;
    find(c, r#"#case-page[data-case="DEMO-2019-001"]"#).await?;
    screenshot(c, "02-demo-case").await?;
    click(c, "#tab-results").await?;
    find(c, "#results-table").await?;
    let t0 = find(c, "#anim-time").await?.text().await?;
    click(c, "#anim-play").await?;
    // Frames come later on a loaded machine: wait for the clock to move rather than a fixed time.
    let moved =
        wait_for("the animation's time to move", || async { Ok(find(c, "#anim-time").await?.text().await? != t0) })
            .await;
    let t1 = find(c, "#anim-time").await?.text().await?;
    assert!(moved.is_ok(), "the animation's time did not move after Play: {t0} then {t1}");
    let v: String = find(c, "#anim-slider").await?.prop("value").await?.unwrap_or_default();
    assert!(v.parse::<f64>().unwrap_or(0.0) > 0.0, "the slider stayed at {v}");
    screenshot(c, "03-demo-results").await?;
    // The animation runs on to rest: its last step is the history's last, where the cars stopped.
    click(c, "#anim-play").await?;
    animation_to_end(c).await?;
    screenshot(c, "03b-demo-at-rest").await?;

    // Running the demo case again: the time from Run to its results on screen. First a measured
    // rest position for the Fiorino (near where it stops, `MEASURED_REST`), which the Monte Carlo
    // study below draws and counts samples within.
    click(c, "#tab-scene").await?;
    let panel = r#"div[data-vehicle-panel="fiorino"]"#;
    for (name, value) in ["rest_x_m", "rest_y_m", "rest_heading_deg"].iter().zip(MEASURED_REST) {
        type_into(c, &format!("{panel} input[name={name}]"), &value.to_string()).await?;
    }
    let before = find(c, "#tab-results").await?.text().await?;
    let (shown, settled) = run_and_time(c, "#run-button").await?;
    assert_ne!(find(c, "#tab-results").await?.text().await?, before, "the Results tab did not change");
    println!("demo case: Run to results on screen {shown:.0} ms (case view updated {settled:.0} ms)");
    // The typed rest position is drawn in the animation, against the computed one.
    find(c, "#anim-svg g.measured-rest path").await?;
    animation_to_end(c).await?;
    c.execute("document.querySelector('#anim-svg').scrollIntoView({block: 'center'});", vec![]).await?;
    screenshot(c, "03c-demo-measured-rest").await?;

    // A new case.
    click(c, "#nav-cases").await?;
    click(c, "#new-case").await?;
    type_into(c, "#case-number", "E2E-2026-007").await?;
    type_into(c, "#case-title", "Frontal offset, Golf and Passat").await?;
    type_into(c, "#case-client", "Example Insurance").await?;
    click(c, "#case-save").await?;
    let row = r#"tr[data-case="E2E-2026-007"]"#;
    find(c, row).await?;
    click(c, &format!("{row} td")).await?;
    find(c, r#"#case-page[data-case="E2E-2026-007"]"#).await?;

    // Two library vehicles.
    click(c, "#tab-vehicles").await?;
    for (label, id) in [("golf", "vw-golf-2012"), ("passat", "vw-passat-2015")] {
        type_into(c, "#add-vehicle-id", id).await?;
        type_into(c, "#add-vehicle-label", label).await?;
        click(c, "#add-vehicle-submit").await?;
        find(c, &format!(r#"#case-vehicles tr[data-vehicle="{label}"]"#)).await?;
    }
    screenshot(c, "04-case-vehicles").await?;

    // Place them and set the speeds by typing, as in `typed_scenario`.
    click(c, "#tab-scene").await?;
    find(c, "#scene-svg").await?;
    click(c, "#add-to-scene-golf").await?;
    click(c, "#add-to-scene-passat").await?;
    let s = typed_scenario();
    for v in s["vehicles"].as_array().expect("vehicles") {
        let panel = format!(r#"div[data-vehicle-panel="{}"]"#, v["id"].as_str().expect("id"));
        for (name, value) in [
            ("x_m", &v["position"]["x_m"]),
            ("y_m", &v["position"]["y_m"]),
            ("heading_deg", &v["position"]["heading_deg"]),
            ("speed_kmh", &v["velocity"]["speed_kmh"]),
        ] {
            type_into(c, &format!("{panel} input[name={name}]"), &value.to_string()).await?;
        }
    }
    type_into(c, "#road-friction", "0.7").await?;

    // An invalid value gets a message naming the field and its unit, and is not taken.
    let speed = r#"div[data-vehicle-panel="golf"] input[name=speed_kmh]"#;
    type_into(c, speed, "fast").await?;
    let msg = find(c, r#"div[data-vehicle-panel="golf"] .field-error"#).await?.text().await?;
    assert!(msg.to_lowercase().contains("km/h"), "the message for a bad speed was: {msg}");
    screenshot(c, "05-invalid-speed").await?;
    type_into(c, speed, "50").await?;
    screenshot(c, "06-scene").await?;

    // Run, and read the results table.
    let (shown, settled) = run_and_time(c, "#run-button").await?;
    find(c, "#results-table").await?;
    println!("Run to results on screen: {shown:.0} ms (this scenario; case view updated {settled:.0} ms)");
    click(c, "#tab-scene").await?;
    let progress =
        c.execute("return document.querySelector('#run-progress').value;", vec![]).await?.as_f64().unwrap_or(0.0);
    assert!(progress > 0.0, "the run reported no progress to the window");
    click(c, "#tab-results").await?;
    screenshot(c, "07-results").await?;
    let expected = simulate_with_cli(&s, tmp);
    for v in expected["vehicles"].as_array().expect("vehicles") {
        let id = v["id"].as_str().expect("id");
        let cell = format!(r#"#results-table tr[data-vehicle="{id}"] td[data-col="delta_v_kmh"]"#);
        let want = v["delta_v_kmh"].as_f64().expect("delta-V");
        let shown: f64 = attr(c, &cell, "data-value").await?.parse()?;
        assert!(
            (shown - want).abs() <= 1e-9 * want.abs().max(1.0),
            "{id}: delta-V shown {shown}, simulate gives {want}"
        );
        let text = find(c, &cell).await?.text().await?;
        assert_eq!(text.trim(), format!("{want:.1}"), "{id}: delta-V text");
        println!("{id}: delta-V {text} km/h in the app, {want:.4} from recontour simulate");
    }

    // The impulse model at the same impact, beside the RODM.
    click(c, "#impulse-run").await?;
    for v in expected["vehicles"].as_array().expect("vehicles") {
        let id = v["id"].as_str().expect("id");
        let cell = format!(r#"#impulse-table tr[data-vehicle="{id}"] td[data-col="delta_v_kmh"]"#);
        let dv: f64 = attr(c, &cell, "data-value").await?.parse()?;
        let rodm = v["delta_v_kmh"].as_f64().expect("delta-V");
        println!("{id}: impulse model delta-V {dv:.2} km/h against the RODM's {rodm:.2}");
        assert!(dv.is_finite() && dv > 0.0, "{id}: impulse delta-V {dv}");
    }
    find(c, r#"#run-list tr[data-model="impulse"]"#).await?;
    screenshot(c, "07b-impulse-check").await?;

    // The same scene checked at half the time step: the changes the window shows against
    // `recontour simulate` on the scenario with `solver.step_check`.
    click(c, "#tab-scene").await?;
    click(c, "#step-check").await?;
    click(c, "#run-button").await?;
    find(c, "#step-check-result").await?;
    screenshot(c, "07c-step-check").await?;
    let mut checked = s.clone();
    checked["solver"] = json!({ "step_check": true });
    let expected_check = simulate_with_cli(&checked, tmp);
    for v in expected_check["step_check"]["vehicles"].as_array().expect("step-check vehicles") {
        let id = v["id"].as_str().expect("id");
        for key in ["delta_v_change_kmh", "rest_shift_m"] {
            let cell = format!(r#"#step-check-result tr[data-vehicle="{id}"] td[data-col="{key}"]"#);
            let want = v[key].as_f64().ok_or(format!("{id}: no {key} in the CLI's check"))?;
            let shown: f64 = attr(c, &cell, "data-value").await?.parse()?;
            assert!((shown - want).abs() <= 1e-9, "{id}: {key} shown {shown}, simulate gives {want}");
        }
        println!(
            "{id}: at half the time step delta-V moves {:.3} km/h, the rest position {:.3} m",
            v["delta_v_change_kmh"], v["rest_shift_m"]
        );
    }
    click(c, "#tab-scene").await?;
    click(c, "#step-check").await?;

    // A third vehicle, then a drag in the scene: the longest frame while the pointer moves.
    click(c, "#tab-vehicles").await?;
    type_into(c, "#add-vehicle-id", "vw-polo-2009").await?;
    type_into(c, "#add-vehicle-label", "polo").await?;
    click(c, "#add-vehicle-submit").await?;
    find(c, r#"#case-vehicles tr[data-vehicle="polo"]"#).await?;
    click(c, "#tab-scene").await?;
    click(c, "#add-to-scene-polo").await?;
    // The pointer goes to the middle of the golf's body, in viewport coordinates. The third
    // vehicle's panel changes the layout, so first bring the scene into view and wait until the
    // body stays put for two frames and is what the browser finds at that point; on a loaded
    // machine the pointer could otherwise land where the golf was a moment ago.
    find(c, r#"#scene-svg g[data-vehicle="polo"]"#).await?;
    let scene_el = find(c, "#scene-svg").await?;
    c.execute("arguments[0].scrollIntoView({block: 'center'});", vec![serde_json::to_value(&scene_el)?]).await?;
    let at = std::cell::Cell::new([0.0f64; 2]);
    wait_for("the golf to stay put under the pointer", || async {
        let found = c
            .execute(
                "const r = () => { const b = document.querySelector('#scene-svg g[data-body=\"golf\"]').getBoundingClientRect(); \
                   return [Math.round(b.x + b.width / 2), Math.round(b.y + b.height / 2)]; }; \
                 const a = r(); \
                 return new Promise(done => requestAnimationFrame(() => requestAnimationFrame(() => { \
                   const b = r(); const e = document.elementFromPoint(b[0], b[1]); \
                   const hit = e && e.closest('g[data-vehicle]'); \
                   done(a[0] === b[0] && a[1] === b[1] && hit && hit.dataset.vehicle === 'golf' ? b : null); })));",
                vec![],
            )
            .await?;
        Ok(match serde_json::from_value::<Option<[f64; 2]>>(found)? {
            Some(p) => {
                at.set(p);
                true
            }
            None => false,
        })
    })
    .await?;
    let at = at.get();
    c.execute(
        "window.__frames = []; window.__stop = false; window.__down = null; window.__up = null; \
         const svg = document.querySelector('#scene-svg'); \
         svg.addEventListener('pointerdown', () => { window.__down ??= performance.now(); }, { capture: true }); \
         svg.addEventListener('pointerup', () => { window.__up ??= performance.now(); }, { capture: true }); \
         const f = (t) => { window.__frames.push(t); if (!window.__stop) requestAnimationFrame(f); }; \
         requestAnimationFrame(f);",
        vec![],
    )
    .await?;
    let mut mouse = MouseActions::new("mouse".into())
        .then(PointerAction::MoveTo { duration: None, x: at[0], y: at[1] })
        .then(PointerAction::Down { button: MOUSE_BUTTON_LEFT });
    for _ in 0..60 {
        mouse = mouse.then(PointerAction::MoveBy { duration: Some(Duration::from_millis(16)), x: 2.0, y: 1.0 });
    }
    mouse = mouse.then(PointerAction::Up { button: MOUSE_BUTTON_LEFT });
    c.perform_actions(mouse).await?;
    // Two more frames before the recorder stops: the one after pointer-up shows the committed move
    // (the scene's state, the panels and the undo list rendered again), and a user sees it too.
    let (frames, down, up): (Vec<f64>, f64, f64) = serde_json::from_value(
        c.execute(
            "return new Promise(done => requestAnimationFrame(() => requestAnimationFrame(() => { \
               window.__stop = true; done([window.__frames, window.__down, window.__up]); })));",
            vec![],
        )
        .await?,
    )?;
    let moving = frames.windows(2).filter(|w| w[1] <= up).map(|w| w[1] - w[0]).fold(0.0, f64::max);
    let release = frames.windows(2).find(|w| w[1] > up).map(|w| w[1] - w[0]).ok_or("no frame after pointer-up")?;
    println!(
        "dragging a vehicle among three: {} frames over {:.0} ms of pointer moves, longest {moving:.1} ms; \
         the frame that shows the committed move {release:.1} ms",
        frames.len(),
        up - down
    );
    // The move is committed on pointer-up and shown at the next render.
    let x_field = r#"div[data-vehicle-panel="golf"] input[name=x_m]"#;
    let moved = wait_for("the dragged golf's x to grow past 0.5 m", || async {
        let x = find(c, x_field).await?.prop("value").await?.unwrap_or_default();
        Ok(x.parse::<f64>().is_ok_and(|x| x > 0.5))
    })
    .await;
    let x = find(c, x_field).await?.prop("value").await?.unwrap_or_default();
    assert!(moved.is_ok(), "the dragged vehicle's x is {x} m, expected it moved right (pointer at {at:?})");
    screenshot(c, "06b-scene-three-vehicles").await?;

    // Import a DXF drawing as a vehicle and find it in the library.
    click(c, "#nav-library").await?;
    find(c, "#screen-library").await?;
    let dxf = std::fs::canonicalize(env_path("RECONTOUR_DXF_FIXTURES").join("lwpolyline_R2018.dxf"))?;
    find(c, "#dxf-file").await?.send_keys(&dxf.display().to_string()).await?;
    type_into(c, "#dxf-template", "vw-golf-2012").await?;
    type_into(c, "#dxf-id", "e2e-drawn-car").await?;
    type_into(c, "#dxf-make", "Drawn").await?;
    type_into(c, "#dxf-model", "Car").await?;
    click(c, "#dxf-preview").await?;
    find(c, "#dxf-preview-svg").await?;
    screenshot(c, "08-dxf-preview").await?;
    click(c, "#dxf-save").await?;
    type_into(c, "#library-search", "e2e-drawn").await?;
    wait_for("the search to leave only the imported vehicle", || async {
        Ok(c.find_all(Locator::Css("#library-list tr[data-vehicle-id]")).await?.len() == 1)
    })
    .await?;
    click(c, r#"#library-list tr[data-vehicle-id="e2e-drawn-car"] td"#).await?;
    find(c, "#contour-svg").await?;
    screenshot(c, "09-library-vehicle").await?;
    photo_overlay(c, tmp).await
}

/// A photo of the demo case's struck A4 (synthetic: the run's final contour seen by a known
/// camera, with five ground markers): the expert adds it, clicks the four markers, types their
/// coordinates and the measured crush, and saves the overlay into the case.
async fn photo_overlay(c: &Client, tmp: &Path) -> Result<(), E> {
    let result = simulate_with_cli(
        &serde_json::from_str(&std::fs::read_to_string(
            repo().join("examples/scenarios/paper-rear-end-fiorino-a4.json"),
        )?)?,
        tmp,
    );
    let a4 = result["vehicles"].as_array().and_then(|v| v.iter().find(|v| v["id"] == "a4")).ok_or("no a4")?;
    let contour: Vec<[f64; 2]> = serde_json::from_value(a4["contour_final_m"].clone())?;
    let crush: Vec<f64> = serde_json::from_value(a4["crush_profile_m"].clone())?;
    let cam = recontour_photo::synthetic::camera();
    let photo = tmp.join("a4-rear.png");
    recontour_photo::synthetic::wreck_photo(&contour, &cam, 1200, 800).save(&photo)?;

    click(c, "#nav-cases").await?;
    click(c, r#"tr[data-case="DEMO-2019-001"] td"#).await?;
    click(c, "#tab-photos").await?;
    find(c, "#photo-file").await?.send_keys(&photo.display().to_string()).await?;
    type_into(c, "#photo-caption", "A4 rear, synthetic").await?;
    click(c, "#photo-add").await?;
    click(c, "#case-photos tr[data-photo] button.overlay-open").await?;
    let img = find(c, "#overlay-photo").await?;
    wait_for("the photo to be shown", || async {
        Ok(c.execute("return document.querySelector('#overlay-photo').complete && document.querySelector('#overlay-photo').clientWidth > 100", vec![]).await?
            == json!(true))
    })
    .await?;
    c.execute("arguments[0].scrollIntoView({block: 'center'});", vec![serde_json::to_value(&img)?]).await?;
    // Click each marker where it is drawn, in viewport coordinates (CSS pixels): relative to the
    // image's box rather than to WebDriver's "in-view centre", which moves if part of it is hidden.
    let [left, top, w, h]: [f64; 4] = serde_json::from_value(
        c.execute(
            "const b = arguments[0].getBoundingClientRect(); return [b.left, b.top, b.width, b.height];",
            vec![serde_json::to_value(&img)?],
        )
        .await?,
    )?;
    for m in recontour_photo::synthetic::marker_points(&cam) {
        let x = left + (m.px[0] + 0.5) / 1200.0 * w;
        let y = top + (m.px[1] + 0.5) / 800.0 * h;
        let mouse = MouseActions::new("mouse".into())
            .then(PointerAction::MoveTo { duration: None, x: x.round(), y: y.round() })
            .then(PointerAction::Down { button: MOUSE_BUTTON_LEFT })
            .then(PointerAction::Up { button: MOUSE_BUTTON_LEFT });
        c.perform_actions(mouse).await?;
    }
    wait_for("five points in the table", || async {
        Ok(c.find_all(Locator::Css("#overlay-points tr[data-point]")).await?.len() == 5)
    })
    .await?;
    screenshot(c, "10-photo-points").await?;
    for (i, m) in recontour_photo::synthetic::MARKERS_M.iter().enumerate() {
        type_into(c, &format!(r#"#overlay-points tr[data-point="{i}"] input[name=x_m]"#), &m[0].to_string()).await?;
        type_into(c, &format!(r#"#overlay-points tr[data-point="{i}"] input[name=y_m]"#), &m[1].to_string()).await?;
    }
    choose(c, "#overlay-vehicle", "a4").await?;
    choose(c, "#overlay-crush-mode", "typed").await?;
    for (k, v) in crush.iter().enumerate() {
        // The expert measured 1 cm more at C3 than the run left.
        let typed = if k == 2 { v + 0.01 } else { *v };
        type_into(c, &format!("#overlay-crush-typed input[name=c{}]", k + 1), &format!("{typed:.4}")).await?;
    }
    click(c, "#overlay-preview").await?;
    find(c, "#overlay-top").await?;
    // Each click lands within a CSS pixel of the marker: about 2 photo pixels at this size.
    let errors: Vec<String> = {
        let mut v = Vec::new();
        for e in c.find_all(Locator::Css(r#"#overlay-points td[data-col="error_px"]"#)).await? {
            v.push(e.text().await?);
        }
        v
    };
    assert_eq!(errors.len(), 5, "{errors:?}");
    let px: Vec<f64> = errors.iter().map(|e| e.replace(',', ".").parse()).collect::<Result<_, _>>()?;
    // Five points for eight unknowns: the spare one makes the errors real, not the exact fit of four.
    assert!(px.iter().all(|e| *e < 3.0) && px.iter().any(|e| *e > 0.0), "reprojection errors {errors:?}");
    let rms: f64 = attr(c, r#"#crush-table [data-col="rms_m"]"#, "data-value").await?.parse()?;
    // One station 1 cm off out of six: RMS 1/sqrt(6) cm, give or take the rounding of the typed values.
    assert!((rms - 0.01 / 6f64.sqrt()).abs() < 2e-4, "crush RMS {rms} m");
    screenshot(c, "11-overlay-preview").await?;
    click(c, "#overlay-save").await?;
    find(c, "#overlay-note").await?;
    wait_for("the two stored overlays in the photo list", || async {
        Ok(c.find_all(Locator::Css(r#"#case-photos tr[data-tags~="overlay"]"#)).await?.len() == 2)
    })
    .await?;
    click(c, "#overlay-top").await?;
    screenshot(c, "12-overlay-saved").await?;

    // The report of the case, built in the app, recorded, and verified by re-running it.
    click(c, "#tab-overview").await?;
    type_into(c, "#report-qualification", "öbuv Sachverständiger für Straßenverkehrsunfälle").await?;
    let started = Instant::now();
    click(c, "#report-build").await?;
    find(c, "#report-note").await?;
    println!("report with the overlay built and recorded in {:.2} s", started.elapsed().as_secs_f64());
    click(c, "#case-reports tr[data-report] button.report-verify").await?;
    find(c, r#"#report-verification[data-ok="yes"]"#).await?;
    screenshot(c, "13-report-verified").await?;
    uncertainty(c, tmp, &result).await?;
    archived(c).await
}

/// The demo case archived: the page says it is read-only and every button that would change the
/// case is disabled, saying why; a run from a window that still offers it (the case archived
/// elsewhere) is refused with the store's message; reopening makes it an open case again.
async fn archived(c: &Client) -> Result<(), E> {
    click(c, "#tab-overview").await?;
    click(c, "#case-archive").await?;
    click(c, "#case-archive-confirm").await?;
    find(c, "#archived-notice").await?;
    for (tab, buttons) in [
        ("overview", &["#report-build"][..]),
        ("vehicles", &["#add-vehicle-submit"]),
        ("photos", &["#photo-add"]),
        ("uncertainty", &["#mc-run", "#fit-run"]),
        ("results", &["#impulse-run"]),
        ("scene", &["#run-button"]),
    ] {
        click(c, &format!("#tab-{tab}")).await?;
        for b in buttons {
            let e = find(c, b).await?;
            assert!(!e.is_enabled().await?, "{b} is enabled in an archived case");
            assert!(e.attr("title").await?.unwrap_or_default().contains("archived"), "{b} does not say why");
        }
    }
    screenshot(c, "16-archived-case").await?;
    let label = find(c, "#tab-results").await?.text().await?;
    let run = find(c, "#run-button").await?;
    c.execute("arguments[0].disabled = false; arguments[0].click();", vec![serde_json::to_value(&run)?]).await?;
    wait_for("the refusal of a run in an archived case", || async {
        Ok(find(c, "#error").await?.text().await?.contains("is archived"))
    })
    .await?;
    assert_eq!(find(c, "#tab-results").await?.text().await?, label, "no run was added");
    click(c, "#tab-overview").await?;
    click(c, "#case-reopen").await?;
    click(c, "#case-reopen-confirm").await?;
    wait_for("the case reopened", || async { Ok(c.find_all(Locator::Css("#archived-notice")).await?.is_empty()) })
        .await?;
    assert_eq!(find(c, ".case-head .badge").await?.text().await?, "Open");
    Ok(())
}

/// Sets a textarea's text as typing would (the UI listens to `input`).
async fn set_text(c: &Client, css: &str, text: &str) -> Result<(), E> {
    let e = find(c, css).await?;
    c.execute(
        "arguments[0].value = arguments[1]; arguments[0].dispatchEvent(new Event('input', { bubbles: true }));",
        vec![serde_json::to_value(&e)?, json!(text)],
    )
    .await?;
    Ok(())
}

/// The Fiorino's rest position (x, y in metres, heading in degrees) typed into the demo case: 0.8 to
/// 1 m from where the Monte Carlo samples stop, so that some fall within the acceptance distance
/// (1 m by default) and some do not.
const MEASURED_REST: [f64; 3] = [-2.55, 0.0, 0.0];

/// The demo case's Uncertainty tab: a Monte Carlo study from the starting spec (its p50 against
/// `recontour montecarlo` with the same spec and seed), then a fit of the Fiorino's speed to its
/// own delta-V from a start 15 km/h off; both recorded in the case.
async fn uncertainty(c: &Client, tmp: &Path, result: &Value) -> Result<(), E> {
    click(c, "#tab-uncertainty").await?;
    wait_for("the starting Monte Carlo spec", || async {
        Ok(find(c, "#mc-spec").await?.prop("value").await?.is_some_and(|v| v.contains("recontour-montecarlo/1")))
    })
    .await?;
    // Edit the spec as rows: the Fiorino's speed sd typed with a decimal comma, the Audi's heading
    // added from the list; the JSON follows, and it is what runs (the command line below gets it).
    let spec_of = |css: &'static str| async move {
        let text = find(c, css).await?.prop("value").await?.unwrap_or_default();
        Ok::<Value, E>(serde_json::from_str(&text)?)
    };
    type_into(c, r#"#mc-params tr[data-path="/vehicles/0/velocity/speed_kmh"] input[name="sd"]"#, "1,5").await?;
    wait_for("the typed sd in the spec", || async {
        Ok(spec_of("#mc-spec").await?["parameters"][0]["distribution"]["sd"] == json!(1.5))
    })
    .await?;
    choose(c, "#mc-add", "/vehicles/1/position/heading_deg").await?;
    find(c, r#"#mc-params tr[data-path="/vehicles/1/position/heading_deg"] select.mc-kind"#).await?;
    let added = spec_of("#mc-spec").await?["parameters"][2].clone();
    assert_eq!(added["path"], json!("/vehicles/1/position/heading_deg"), "the added row in the spec: {added}");
    assert_eq!(added["distribution"]["kind"], json!("normal"));
    c.execute("document.querySelector('#mc-params').scrollIntoView({block: 'start'});", vec![]).await?;
    screenshot(c, "14a-study-rows").await?;
    let spec = find(c, "#mc-spec").await?.prop("value").await?.unwrap_or_default();
    type_into(c, "#mc-samples", "40").await?;
    type_into(c, "#mc-seed", "11").await?;
    let started = Instant::now();
    click(c, "#mc-run").await?;
    find(c, "#mc-results").await?;
    println!("Monte Carlo, 40 samples of the demo case, in the app: {:.2} s", started.elapsed().as_secs_f64());
    let shown =
        find(c, r#"#mc-table tr[data-vehicle="fiorino"][data-quantity="delta-V (km/h)"] .p50"#).await?.text().await?;
    let spec_file = tmp.join("mc-spec.json");
    std::fs::write(&spec_file, &spec)?;
    let out = tmp.join("mc.json");
    // The demo case's scenario as the app has it: the example with the typed rest position.
    let mut scenario: Value = serde_json::from_str(&std::fs::read_to_string(
        repo().join("examples/scenarios/paper-rear-end-fiorino-a4.json"),
    )?)?;
    let [x, y, h] = MEASURED_REST;
    scenario["vehicles"][0]["measured"] = json!({ "rest": { "x_m": x, "y_m": y, "heading_deg": h } });
    let scenario_file = tmp.join("mc-scenario.json");
    std::fs::write(&scenario_file, scenario.to_string())?;
    let status = Command::new(env_path("RECONTOUR_CLI"))
        .arg("montecarlo")
        .arg(&scenario_file)
        .args(["--spec"])
        .arg(&spec_file)
        .args(["-n", "40", "--seed", "11", "--out"])
        .arg(&out)
        .stdout(Stdio::null())
        .status()?;
    assert!(status.success(), "recontour montecarlo failed");
    let cli: Value = serde_json::from_str(&std::fs::read_to_string(&out)?)?;
    let p50 = cli["vehicles"][0]["delta_v_kmh"]["p50"].as_f64().ok_or("p50")?;
    assert_eq!(shown, format!("{p50:.1}"), "the app's p50 against the command line's");
    // The percentiles' confidence intervals: the median's bounded on both sides, the 95th
    // percentile's open above (40 samples cannot bound it: 0.95^40 > 2.5 %).
    let row = r#"#mc-table tr[data-vehicle="fiorino"][data-quantity="delta-V (km/h)"]"#;
    let ci50 = find(c, &format!("{row} .ci-p50")).await?.text().await?;
    let ci = &cli["vehicles"][0]["delta_v_kmh"]["ci95"];
    let (lo, hi) = (ci["p50"][0].as_f64().ok_or("ci low")?, ci["p50"][1].as_f64().ok_or("ci high")?);
    assert!(lo <= p50 && p50 <= hi, "the median {p50} outside its interval {lo}..{hi}");
    assert_eq!(ci50, format!("{lo:.1} to {hi:.1}"), "the app's interval of the median against the command line's");
    let ci95 = find(c, &format!("{row} .ci-p95")).await?.text().await?;
    assert!(ci["p95"][1].is_null() && ci95.starts_with("≥ "), "the 95th percentile's interval reads {ci95:?}");
    let done = wait_for("the progress to read 40 / 40", || async {
        Ok(find(c, "#study-progress-text").await?.text().await? == "40 / 40 runs")
    })
    .await;
    let text = find(c, "#study-progress-text").await?.text().await?;
    assert!(done.is_ok(), "the study's progress reads {text:?}, expected \"40 / 40 runs\"");
    find(c, "#mc-scatter circle.rest-dot").await?;
    // The measured rest position is drawn, and the fraction within it is the command line's.
    find(c, "#mc-scatter circle.measured-rest").await?;
    let within = cli["vehicles"][0]["within_rest_fraction"].as_f64().ok_or("within_rest_fraction")?;
    assert!(within > 0.0 && within < 1.0, "the measured rest should split the samples, {within} are within");
    let line = find(c, r#"#mc-results li[data-vehicle="fiorino"]"#).await?.text().await?;
    let expected = format!("within the measured rest position in {:.1} %", 100.0 * within);
    assert!(line.contains(&expected), "the app says {line:?}, the command line {expected:?}");
    c.execute("document.querySelector('#mc-results').scrollIntoView({block: 'start'});", vec![]).await?;
    screenshot(c, "14-montecarlo").await?;

    let dv = result["vehicles"][0]["delta_v_kmh"].as_f64().ok_or("delta-V")?;
    let fit = json!({
        "format": "recontour-fit/1",
        "unknowns": [{ "path": "/vehicles/0/velocity/speed_kmh", "label": "speed of the Fiorino", "min": 5, "max": 60, "start": 40 }],
        "measurements": [{ "kind": "delta_v", "vehicle": "fiorino", "delta_v_kmh": dv, "sd_kmh": 1 }]
    });
    set_text(c, "#fit-spec", &fit.to_string()).await?;
    // The rows follow the JSON.
    let start = r#"#fit-unknown-rows tr[data-path="/vehicles/0/velocity/speed_kmh"] input[name="start"]"#;
    wait_for("the fit's unknown as a row", || async {
        Ok(c.find_all(Locator::Css(start)).await?.len() == 1
            && find(c, start).await?.prop("value").await?.as_deref() == Some("40"))
    })
    .await?;
    click(c, "#fit-run").await?;
    find(c, "#fit-results").await?;
    let fitted: f64 = find(c, "#fit-unknowns .fitted").await?.text().await?.parse()?;
    assert!((fitted - 25.0).abs() < 1.0, "fitted speed {fitted} km/h, the scenario's is 25");
    wait_for("both studies in the list", || async {
        Ok(c.find_all(Locator::Css("#study-list tbody tr")).await?.len() == 2)
    })
    .await?;
    c.execute("document.querySelector('#fit-results').scrollIntoView({block: 'start'});", vec![]).await?;
    screenshot(c, "15-fit").await?;
    Ok(())
}
