//! A seeded mutation fuzzer for the mesh readers (STL ASCII and binary, COLLADA, OBJ through
//! mesh-loader, behind [`loopsim::robot::mesh::read`]), run as a test like `fuzz_urdf.rs`.
//!
//! Seeds: small meshes of each format written here, and the published robots' meshes when
//! `scripts/setup.sh` installed them (a few of each format). Mutations: byte flips, truncation,
//! insertion of bytes and of numbers (nan, inf, 1e308, −0, huge counts), deletion and duplication
//! of lines, and the binary STL's triangle count changed. The property: no panic escapes, no
//! hang (each case within [`CASE_LIMIT`]), and every mesh read is non-empty, with finite
//! vertices and triangles indexing them. `LOOPSIM_FUZZ_CASES` and `LOOPSIM_FUZZ_SEED` as for the
//! URDF fuzzer.

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

use loopsim::robot::mesh::read;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Cases in a default (CI) run (about a millisecond each).
const DEFAULT_CASES: u64 = 2000;
const CASE_LIMIT: Duration = Duration::from_secs(20);

const OBJ: &str =
    "o cube\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 2 5\n";
const DAE: &str = r##"<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<asset><unit meter="0.001"/><up_axis>Y_UP</up_axis></asset>
<library_geometries><geometry id="g"><mesh>
<source id="p"><float_array id="pa" count="9">0 0 0 1 0 0 0 1 0</float_array>
<technique_common><accessor source="#pa" count="3" stride="3"><param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
<vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
<triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
</mesh></geometry></library_geometries>
<library_visual_scenes><visual_scene id="s"><node><instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
<scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
"##;

fn binary_stl() -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b[..5].copy_from_slice(b"solid"); // as many exporters begin a binary header
    b.extend_from_slice(&2u32.to_le_bytes());
    for tri in [
        [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    ] {
        b.extend_from_slice(&[0u8; 12]);
        for v in tri {
            for c in v {
                b.extend_from_slice(&c.to_le_bytes());
            }
        }
        b.extend_from_slice(&[0u8; 2]);
    }
    b
}

fn ascii_stl() -> Vec<u8> {
    b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n".to_vec()
}

/// (file name, bytes) seeds: the hand-written ones, and up to three published meshes per format.
fn seeds() -> Vec<(String, Vec<u8>)> {
    let mut out = vec![
        ("a.stl".to_string(), ascii_stl()),
        ("b.stl".to_string(), binary_stl()),
        ("c.obj".to_string(), OBJ.as_bytes().to_vec()),
        ("d.dae".to_string(), DAE.as_bytes().to_vec()),
    ];
    let dir = crate::common::repo().join("target/published-robots/example-robot-data-6.0.0/cmeel.prefix/share/example-robot-data/robots");
    for ext in ["stl", "dae", "obj"] {
        let mut found: Vec<PathBuf> = Vec::new();
        collect(&dir, ext, &mut found);
        found.sort_by_key(|p| std::fs::metadata(p).map_or(u64::MAX, |m| m.len()));
        for p in found.into_iter().take(3) {
            out.push((
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            ));
        }
    }
    out
}

fn collect(dir: &Path, ext: &str, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            collect(&p, ext, out);
        } else if p.extension().is_some_and(|x| x.eq_ignore_ascii_case(ext)) {
            out.push(p);
        }
    }
}

fn mutate(bytes: &[u8], rng: &mut ChaCha8Rng) -> Vec<u8> {
    let mut b = bytes.to_vec();
    for _ in 0..rng.random_range(1..4) {
        if b.is_empty() {
            b.push(b'0');
        }
        let at = rng.random_range(0..b.len());
        match rng.random_range(0..7) {
            0 => b[at] ^= 1 << rng.random_range(0..8),
            1 => b.truncate(at),
            2 => {
                let word = [
                    "nan",
                    "inf",
                    "-inf",
                    "1e308",
                    "-0",
                    "99999999999",
                    "-1",
                    "4294967295",
                ][rng.random_range(0..8)];
                b.splice(at..at, word.bytes());
            }
            3 => {
                let n = rng.random_range(1..16);
                let noise: Vec<u8> = (0..n).map(|_| rng.random()).collect();
                b.splice(at..at, noise);
            }
            4 => {
                let end = (at + rng.random_range(1..200)).min(b.len());
                b.drain(at..end);
            }
            5 => {
                let end = (at + rng.random_range(1..200)).min(b.len());
                let copy = b[at..end].to_vec();
                b.splice(end..end, copy);
            }
            _ => {
                if b.len() >= 84 {
                    let n: u32 = rng.random_range(0..u32::MAX);
                    b[80..84].copy_from_slice(&n.to_le_bytes());
                }
            }
        }
    }
    b
}

/// A finding for one input, if it breaks the property.
fn check(name: String, bytes: Vec<u8>) -> Option<String> {
    let (tx, rx) = mpsc::channel();
    let label = name.clone();
    std::thread::spawn(move || {
        let r = std::panic::catch_unwind(|| read(Path::new(&name), bytes));
        let _ = tx.send(r);
    });
    match rx.recv_timeout(CASE_LIMIT) {
        Err(_) => Some(format!("{label}: hung for more than {CASE_LIMIT:?}")),
        Ok(Err(_)) => Some(format!("{label}: a panic escaped the reader")),
        Ok(Ok(Err(_))) => None,
        Ok(Ok(Ok(m))) => {
            let n = m.vertices.len() as u32;
            let bad = m.triangles.is_empty()
                || m.vertices.iter().flatten().any(|v| !v.is_finite())
                || m.triangles.iter().flatten().any(|&i| i >= n);
            bad.then(|| {
                format!("{label}: read as a mesh that is empty, not finite or badly indexed")
            })
        }
    }
}

#[test]
fn mutated_meshes_never_panic_hang_or_read_as_broken_meshes() {
    let cases: u64 = std::env::var("LOOPSIM_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(DEFAULT_CASES);
    let seed: u64 = std::env::var("LOOPSIM_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1);
    let seeds = seeds();
    // Every seed reads as it is.
    for (name, bytes) in &seeds {
        let m = read(Path::new(name), bytes.clone());
        assert!(m.is_ok(), "seed {name}: {m:?}");
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut findings = Vec::new();
    for k in 0..cases {
        let (name, bytes) = &seeds[rng.random_range(0..seeds.len())];
        if let Some(f) = check(name.clone(), mutate(bytes, &mut rng)) {
            findings.push(format!("case {k}: {f}"));
        }
    }
    assert!(
        findings.is_empty(),
        "{} finding(s): {findings:#?}",
        findings.len()
    );
}
