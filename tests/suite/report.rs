//! `loopsim report`: pages of a run (the cart LQR), of two small sweeps (a 2-D grid and a Monte
//! Carlo one) and of a reproduction (the DOB paper, the fastest), checked at the markup level
//! (plot counts from the input, numbers equal to the text summaries of `inspect` and `sweep`) and
//! rendered by headless Chromium, whose screenshots must not be blank.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use loopsim::sweep::table::{Table, Values};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Runs the CLI from the repository root.
fn loopsim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_loopsim"))
        .args(args)
        .current_dir(root())
        .env("LOOPSIM_CACHE_DIR", "off")
        .output()
        .expect("the loopsim binary runs")
}

fn ok(args: &[&str]) -> String {
    let out = loopsim(args);
    assert!(
        out.status.success(),
        "loopsim {args:?} failed: {}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// `loopsim report INPUT --out PAGE` and the page's text.
fn report(input: &Path, page: &Path) -> String {
    let said = ok(&[
        "report",
        input.to_str().unwrap(),
        "--out",
        page.to_str().unwrap(),
    ]);
    assert!(said.contains("written") && said.contains("plots"), "{said}");
    std::fs::read_to_string(page).unwrap()
}

fn svg_count(html: &str) -> usize {
    html.matches("<svg").count()
}

/// The page must be self-contained: no script, nothing fetched.
fn assert_self_contained(html: &str) {
    for bad in ["<script", "http://", "https://", "<link", "@import", "src="] {
        let hits = html.matches(bad).count();
        // plotters' SVG root carries the SVG namespace URI, an identifier that is never fetched.
        let allowed = if bad == "http://" {
            html.matches("xmlns=\"http://www.w3.org/2000/svg\"").count()
        } else {
            0
        };
        assert_eq!(hits, allowed, "the page holds {bad}");
    }
}

/// The chromium binary; the test fails (it does not skip) when it is missing.
fn chromium() -> PathBuf {
    let out = Command::new("which")
        .arg("chromium")
        .output()
        .expect("`which` runs");
    let path = String::from_utf8_lossy(&out.stdout).trim().to_string();
    assert!(
        out.status.success() && !path.is_empty(),
        "chromium is not installed: run `bash scripts/setup.sh` (it installs the Debian package `chromium`), then the tests again"
    );
    PathBuf::from(path)
}

/// Renders `page` with headless Chromium at 1280 × 2000 and returns the screenshot's RGB pixels.
fn screenshot(page: &Path, dir: &Path) -> (usize, usize, Vec<[u8; 3]>) {
    let png = dir.join(format!(
        "{}.png",
        page.file_stem().unwrap().to_string_lossy()
    ));
    let profile = tempfile::tempdir().unwrap();
    let out = Command::new(chromium())
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            &format!("--user-data-dir={}", profile.path().display()),
            &format!("--screenshot={}", png.display()),
            "--window-size=1280,2000",
            &format!("file://{}", page.canonicalize().unwrap().display()),
        ])
        .output()
        .unwrap();
    assert!(
        png.is_file(),
        "chromium wrote no screenshot: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut decoder =
        png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png).unwrap()));
    decoder.set_transformations(png::Transformations::normalize_to_color8());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    assert!(
        channels >= 3,
        "a colour screenshot, got {:?}",
        info.color_type
    );
    let pixels = buf[..info.buffer_size()]
        .chunks(channels)
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    (info.width as usize, info.height as usize, pixels)
}

/// The share of pixels that differ from the white background by more than 24 in a channel
/// (anti-aliased text and lines shade off into near-white: those edges are not counted).
fn ink(pixels: &[[u8; 3]]) -> f64 {
    let inked = pixels
        .iter()
        .filter(|p| p.iter().any(|c| *c < 255 - 24))
        .count();
    inked as f64 / pixels.len() as f64
}

/// Pixels within 30 per channel of `rgb` (a plant's line colour), as a share.
fn share_of(pixels: &[[u8; 3]], rgb: [u8; 3]) -> f64 {
    let near = |p: &[u8; 3]| p.iter().zip(rgb).all(|(a, b)| a.abs_diff(b) <= 30);
    pixels.iter().filter(|p| near(p)).count() as f64 / pixels.len() as f64
}

/// A rendered page is not blank: at least 2 % of its pixels inked. Measured at 1280 × 2000: the
/// cart run's page 7–9 %, the sweep pages 4–8 %, the reproduction 4 %; a page holding only its
/// title and footer inks 0.2 %.
const MIN_INK: f64 = 0.02;

/// The values after `label` on the lines of `text` that hold it, split at ", ".
fn listed<'a>(text: &'a str, label: &str) -> Vec<Vec<&'a str>> {
    text.lines()
        .filter_map(|l| {
            l.split_once(label)
                .map(|(_, r)| r.trim().split(", ").collect())
        })
        .collect()
}

#[test]
fn a_run_page_plots_every_state_twice_and_every_input_with_the_inspect_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("cart.rrd");
    ok(&[
        "run",
        "scenarios/cart_pendulum_lqr.toml",
        "--out",
        rrd.to_str().unwrap(),
    ]);
    let page = dir.path().join("cart.html");
    let html = report(&rrd, &page);
    assert_self_contained(&html);
    let rec = loopsim::record::read::read_recording(&rrd).unwrap();
    let layout = rec.layout().expect("the recording's layout");
    let plants = rec.traces().len();
    assert_eq!(plants, 2, "the scenario runs physics and analytic");
    // One plot per state (both plants), one per state of the difference, one per input.
    assert_eq!(
        svg_count(&html),
        2 * layout.states.len() + layout.inputs.len()
    );
    // The numbers of `loopsim inspect` on the same file, cell for cell: final state (physics,
    // analytic in one row per state), peak inputs, and the largest differences.
    let text = ok(&["inspect", rrd.to_str().unwrap()]);
    let finals = listed(&text, "final:");
    let peaks = listed(&text, "peak |input|:");
    assert_eq!((finals.len(), peaks.len()), (plants, plants), "{text}");
    for (i, state) in layout.states.iter().enumerate() {
        let value = |plant: usize| {
            finals[plant][i]
                .strip_prefix(&format!("{state} = "))
                .unwrap()
        };
        let row = format!("<td>{}</td><td>{}</td></tr>", value(0), value(1));
        assert!(html.contains(&row), "final {state}: {row} not in the page");
    }
    for (i, input) in layout.inputs.iter().enumerate() {
        let value = |plant: usize| peaks[plant][i].strip_prefix(&format!("{input} ")).unwrap();
        let cells = format!("<td>{}</td><td>{}</td>", value(0), value(1));
        assert!(
            html.contains(&cells),
            "peak {input}: {cells} not in the page"
        );
    }
    // The force limit comes from the URDF's <limit effort="100">.
    assert!(html.contains("<td>100</td></tr>") && html.contains("limit ±100"));
    let diffs = text
        .split("max |Δ| per state:")
        .nth(1)
        .expect("the differences");
    // The rest of the header line is empty; one line per state follows.
    for line in diffs.lines().skip(1).take(layout.states.len()) {
        let mut words = line.split_whitespace();
        let (state, max) = (words.next().unwrap(), words.next().unwrap());
        let at = line
            .split("at t = ")
            .nth(1)
            .unwrap()
            .trim_end_matches(" s)");
        let row = format!("<td class=\"l\">{state}</td><td>{max}</td><td>{at}</td>");
        assert!(html.contains(&row), "difference {row} not in the page");
    }
    // The plants' fixed colours, in plotters' SVG spelling.
    assert!(html.contains("#4682DC") && html.contains("#F09628"));
    let (w, h, pixels) = screenshot(&page, dir.path());
    assert_eq!((w, h), (1280, 2000));
    let inked = ink(&pixels);
    assert!(
        inked > MIN_INK,
        "the run page rendered almost blank: {:.2} % inked",
        100.0 * inked
    );
    // The plots were drawn, not only the tables: the analytic orange (drawn over the physics
    // line) covers a measurable area; the colour key's one swatch alone is 0.01 %.
    let orange = share_of(&pixels, [240, 150, 40]);
    eprintln!(
        "run page: {:.2} % inked, {:.3} % orange",
        100.0 * inked,
        100.0 * orange
    );
    assert!(
        orange > 0.0005,
        "analytic orange covers {:.3} %",
        100.0 * orange
    );
}

/// A sweep file of the cart LQR in `dir` with the given axes (and samples line).
fn sweep_file(dir: &Path, name: &str, body: &str) -> PathBuf {
    let scenario = root().join("scenarios/cart_pendulum_lqr.toml");
    let text = format!(
        "[sweep]\nscenario = \"{}\"\nexpect = false\n{body}",
        scenario.display()
    );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

/// `loopsim sweep FILE --out PREFIX`: its text summary and its table.
fn sweep(file: &Path, prefix: &Path) -> (String, Table) {
    let text = ok(&[
        "sweep",
        file.to_str().unwrap(),
        "--jobs",
        "2",
        "--out",
        prefix.to_str().unwrap(),
    ]);
    let table = Table::read_parquet(&prefix.with_extension("parquet")).unwrap();
    (text, table)
}

/// The rate lines of a sweep's summary (`failed`, `… did not converge`) are on the page as the
/// same "k of n: p % (95 % CI lo–hi %, Wilson)".
fn assert_same_rates(text: &str, html: &str) {
    let rates: Vec<&str> = text
        .lines()
        .filter(|l| l.contains("Wilson"))
        .map(|l| {
            l.split_once("converge ")
                .or_else(|| l.split_once("failed "))
                .unwrap()
                .1
                .trim()
        })
        .collect();
    assert!(rates.len() >= 3, "failed, and one line per plant: {text}");
    for r in rates {
        assert!(
            html.contains(&format!("<td>{r}</td>")),
            "`{r}` not on the page"
        );
    }
}

#[test]
fn sweep_pages_hold_a_region_map_per_plant_or_a_histogram_per_quantity() {
    let dir = tempfile::tempdir().unwrap();
    let grid = sweep_file(
        dir.path(),
        "grid",
        "[sweep.converged]\ntheta = 0.05\n[[axis]]\nkey = \"initial.theta\"\nlinspace = { from = -1.2, to = 1.2, n = 4 }\n[[axis]]\nkey = \"initial.theta_dot\"\nlinspace = { from = -4.0, to = 4.0, n = 3 }\n",
    );
    let (text, table) = sweep(&grid, &dir.path().join("grid"));
    let page = dir.path().join("grid.html");
    let html = report(&dir.path().join("grid.parquet"), &page);
    assert_self_contained(&html);
    let plants = table
        .columns
        .iter()
        .filter(|c| c.name.ends_with(".converged"))
        .count();
    assert_eq!(plants, 2);
    assert_eq!(svg_count(&html), plants, "one region map per plant");
    assert_same_rates(&text, &html);
    // The CSV of the same sweep gives the same page.
    let from_csv = report(
        &dir.path().join("grid.csv"),
        &dir.path().join("grid_csv.html"),
    );
    assert_eq!(svg_count(&from_csv), plants);
    let (_, _, pixels) = screenshot(&page, dir.path());
    assert!(
        ink(&pixels) > MIN_INK,
        "grid page {:.2} % inked",
        100.0 * ink(&pixels)
    );

    let mc = sweep_file(
        dir.path(),
        "mc",
        "seed = 7\nsamples = 8\n[sweep.converged]\ntheta = 0.01\n[[axis]]\nkey = \"urdf.link.pole.mass\"\nuniform = { low = 0.7, high = 1.3 }\nrelative = true\n",
    );
    let (text, table) = sweep(&mc, &dir.path().join("mc"));
    let page = dir.path().join("mc.html");
    let html = report(&dir.path().join("mc.parquet"), &page);
    assert_self_contained(&html);
    // One histogram per measured quantity of a plant (settling, final values, peak inputs) that
    // some run measured, the plants overlaid in it.
    let quantities = table
        .columns
        .iter()
        .filter_map(|c| c.name.strip_prefix("physics."))
        .filter(|q| {
            ["settling_s.", "final.", "peak_input."]
                .iter()
                .any(|p| q.starts_with(p))
        })
        .filter(|q| {
            ["physics", "analytic"].iter().any(|p| {
                match table.column(&format!("{p}.{q}")).map(|c| &c.values) {
                    Some(Values::F64(v)) => v.iter().flatten().any(|x| x.is_finite()),
                    _ => false,
                }
            })
        })
        .count();
    assert_eq!(
        quantities,
        1 + 4 + 1,
        "θ's settling, 4 final states, the force"
    );
    assert_eq!(svg_count(&html), quantities);
    assert_same_rates(&text, &html);
    let (_, _, pixels) = screenshot(&page, dir.path());
    assert!(
        ink(&pixels) > MIN_INK,
        "Monte Carlo page {:.2} % inked",
        100.0 * ink(&pixels)
    );
}

#[test]
fn bad_inputs_are_located_errors_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let junk = dir.path().join("junk.rrd");
    std::fs::write(&junk, "not a recording").unwrap();
    let text = dir.path().join("notes.txt");
    std::fs::write(&text, "hello").unwrap();
    let json = dir.path().join("other.json");
    std::fs::write(&json, "{\"a\": 1}").unwrap();
    let missing = dir.path().join("missing.rrd");
    for (input, says) in [
        (&missing, "no such file"),
        (&junk, "not a rerun recording"),
        (&text, "unknown kind of input"),
        (&json, "not a reproduction's JSON"),
    ] {
        let out = loopsim(&["report", input.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(
            err.contains(&input.display().to_string()) && err.contains(says),
            "{err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn a_reproduction_page_has_a_bar_pair_per_headline_with_two_numbers_and_every_verdict() {
    let dir = tempfile::tempdir().unwrap();
    let prefix = dir.path().join("dob");
    // `report reproduce` runs the reproduction (writing PREFIX.md, .csv, .json), then the page.
    ok(&[
        "report",
        "reproduce",
        "dob",
        "--out",
        prefix.to_str().unwrap(),
    ]);
    let page = prefix.with_extension("html");
    let html = std::fs::read_to_string(&page).unwrap();
    assert_self_contained(&html);
    // The same page from the JSON alone.
    let again = report(
        &prefix.with_extension("json"),
        &dir.path().join("again.html"),
    );
    assert_eq!(svg_count(&again), svg_count(&html));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(prefix.with_extension("json")).unwrap())
            .unwrap();
    let headlines = json["headlines"].as_array().unwrap();
    let numeric = headlines
        .iter()
        .filter(|h| h["paper_value"].is_f64() && h["sandbox_value"].is_f64())
        .count();
    assert!(numeric >= 1, "the DOB paper has numbers on both sides");
    assert_eq!(
        svg_count(&html),
        numeric,
        "one bar pair per headline with two numbers"
    );
    // Every headline's verdict is in the table, spelled as the markdown report spells it.
    let md = std::fs::read_to_string(prefix.with_extension("md")).unwrap();
    for h in headlines {
        let (tag, detail) = h["verdict"].as_object().unwrap().iter().next().unwrap();
        let word = match tag.as_str() {
            "Reproduced" => "reproduced",
            "NotReproduced" => "not reproduced",
            "NotComparable" => "not comparable",
            other => panic!("verdict {other}"),
        };
        let why = detail
            .as_object()
            .unwrap()
            .values()
            .next()
            .unwrap()
            .as_str()
            .unwrap();
        let quantity = h["quantity"].as_str().unwrap();
        assert!(
            md.contains(&format!("- {quantity}: {word} — ")),
            "{quantity}"
        );
        let escaped = why
            .replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
            .replace('"', "&quot;")
            .replace('\'', "&#39;");
        assert!(
            html.contains(&format!("<td>{word}</td><td>{escaped}</td>")),
            "{quantity}: {why}"
        );
    }
    assert!(html.contains(json["citation"]["title"].as_str().unwrap()));
    let (_, _, pixels) = screenshot(&page, dir.path());
    assert!(
        ink(&pixels) > MIN_INK,
        "reproduction page {:.2} % inked",
        100.0 * ink(&pixels)
    );
}

/// A recording reported from another folder keeps its units and limits: the recording holds the
/// scenario's absolute path (`meta/scenario_path`), from which its robot is rebuilt. Before, only
/// places relative to the working directory and the recording were tried, and from elsewhere
/// the page said the robot "could not be rebuilt".
#[test]
fn a_recording_reported_from_another_folder_keeps_its_units_and_limits() {
    let d = tempfile::tempdir().unwrap();
    let rrd = d.path().join("r.rrd");
    ok(&[
        "run",
        "scenarios/cart_pendulum_lqr.toml",
        "--out",
        rrd.to_str().unwrap(),
    ]);
    let elsewhere = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_loopsim"))
        .args(["report", rrd.to_str().unwrap(), "--out", "page.html"])
        .current_dir(elsewhere.path())
        .env("LOOPSIM_CACHE_DIR", "off")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let html = std::fs::read_to_string(elsewhere.path().join("page.html")).unwrap();
    let scenario = std::fs::canonicalize(root().join("scenarios/cart_pendulum_lqr.toml")).unwrap();
    assert!(
        html.contains(&format!("as if the scenario were {}", scenario.display())),
        "no units: {}",
        html.lines()
            .find(|l| l.contains("Units and"))
            .unwrap_or("no note")
    );
    assert!(!html.contains("could not be rebuilt"));
}
