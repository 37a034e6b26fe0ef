//! The meshes a URDF references: where they are (ROS's `package://` resolution) and what they
//! hold (triangles read by the `mesh-loader` crate: STL, COLLADA, OBJ), parsed once per file for
//! the whole process (a sweep's runs share them).
//!
//! `package://NAME/rest` is looked up, in order, in the scenario's `[model] package_paths`, in
//! `ROS_PACKAGE_PATH` (each entry a package folder named NAME or a folder holding one), in
//! `AMENT_PREFIX_PATH` (`PREFIX/share/NAME`), and among the URDF's own ancestors (a folder named
//! NAME, or one holding a `package.xml` whose `<name>` is NAME), as ROS's resource retriever and
//! Pinocchio's parser search; `package://loopsim/…` last in the source tree of this build
//! ([`OWN_PACKAGE`]). `file://PATH` and plain paths are read as written, a relative one against
//! the URDF's folder.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

/// A triangle mesh in its file's frame and unit converted to metres (COLLADA's `<unit>` and
/// `<up_axis>` applied), not yet scaled by the URDF's `scale`.
#[derive(Clone, Debug, PartialEq)]
pub struct TriangleMesh {
    pub vertices: Vec<[f32; 3]>,
    /// Per-vertex normals (empty when the file has none).
    pub normals: Vec<[f32; 3]>,
    pub triangles: Vec<[u32; 3]>,
    /// The file's own colour (COLLADA's or OBJ's material diffuse colour), linear RGBA.
    pub color: Option<[f32; 4]>,
}

impl TriangleMesh {
    /// The mesh as drawn in recordings: vertices of equal position welded, at most
    /// `max_triangles` triangles (meshoptimizer's edge-collapse simplification, within
    /// `max_error` of the mesh's extent), unused vertices dropped, and smooth per-vertex normals
    /// (area-weighted face normals). Collisions use the full mesh.
    pub fn for_drawing(&self, max_triangles: usize, max_error: f32) -> TriangleMesh {
        let flat: Vec<u32> = self.triangles.iter().flatten().copied().collect();
        let (count, remap) = meshopt::generate_vertex_remap(&self.vertices, Some(&flat));
        let mut indices = meshopt::remap_index_buffer(Some(&flat), count, &remap);
        let welded = meshopt::remap_vertex_buffer(&self.vertices, count, &remap);
        if indices.len() > 3 * max_triangles {
            let fewer = meshopt::simplify_decoder(
                &indices,
                &welded,
                3 * max_triangles,
                max_error,
                meshopt::SimplifyOptions::None,
                None,
            );
            if !fewer.is_empty() {
                indices = fewer;
            }
        }
        // Keep only the vertices the triangles use, in first-use order.
        let mut new_index = vec![u32::MAX; welded.len()];
        let mut vertices = Vec::new();
        for i in indices.iter_mut() {
            let k = *i as usize;
            if new_index[k] == u32::MAX {
                new_index[k] = vertices.len() as u32;
                vertices.push(welded[k]);
            }
            *i = new_index[k];
        }
        let triangles: Vec<[u32; 3]> = indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect();
        TriangleMesh {
            normals: smooth_normals(&vertices, &triangles),
            vertices,
            triangles,
            color: self.color,
        }
    }
}

/// Per-vertex normals: the sum of the adjacent faces' normals weighted by their areas (the cross
/// product's length), normalised.
fn smooth_normals(vertices: &[[f32; 3]], triangles: &[[u32; 3]]) -> Vec<[f32; 3]> {
    let mut n = vec![[0.0f32; 3]; vertices.len()];
    for t in triangles {
        let [a, b, c] = t.map(|i| vertices[i as usize]);
        let (u, v) = (
            [b[0] - a[0], b[1] - a[1], b[2] - a[2]],
            [c[0] - a[0], c[1] - a[1], c[2] - a[2]],
        );
        let f = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        for &i in t {
            for a in 0..3 {
                n[i as usize][a] += f[a];
            }
        }
    }
    for v in &mut n {
        let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if len > 0.0 {
            v.iter_mut().for_each(|x| *x /= len);
        }
    }
    n
}

/// Where a `<mesh filename>` was looked for: the URI's scheme and every candidate tried.
#[derive(Clone, Debug, PartialEq)]
pub struct NotFound {
    pub searched: Vec<PathBuf>,
    /// Where package folders were looked for, each with what it gave (for `package://`).
    pub sources: Vec<String>,
}

/// The package of loopsim's own meshes (`package://loopsim/assets/meshes/…`, the bundled
/// robots'): found like any other, and last in the source tree this build was compiled from, so
/// that a bundled URDF copied elsewhere to be edited still finds them.
pub const OWN_PACKAGE: &str = "loopsim";

/// The folders `package://` names are searched in, in order, beside the URDF's ancestors.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PackagePaths {
    /// `[model] package_paths` (relative to the scenario, already resolved).
    pub scenario: Vec<PathBuf>,
}

impl PackagePaths {
    /// The candidate folders for package `name`, in search order (without the URDF's ancestors).
    fn roots(&self, name: &str) -> Vec<PathBuf> {
        let mut out = Vec::new();
        let env = |var: &str| -> Vec<PathBuf> {
            std::env::var_os(var)
                .map(|v| {
                    std::env::split_paths(&v)
                        .filter(|p| !p.as_os_str().is_empty())
                        .collect()
                })
                .unwrap_or_default()
        };
        for dir in self.scenario.iter().cloned().chain(env("ROS_PACKAGE_PATH")) {
            // A path entry is a package itself, a folder of packages, or names it by package.xml.
            if dir.file_name().is_some_and(|f| f == name)
                || package_name(&dir).as_deref() == Some(name)
            {
                out.push(dir.clone());
            }
            out.push(dir.join(name));
        }
        for prefix in env("AMENT_PREFIX_PATH") {
            out.push(prefix.join("share").join(name));
        }
        out
    }
}

impl PackagePaths {
    /// What each source of package folders holds, for a message.
    fn describe(&self, name: &str) -> Vec<String> {
        let var = |v: &str| match std::env::var_os(v) {
            None => format!("{v} (unset)"),
            Some(p) => format!("{v} ({} entries)", std::env::split_paths(&p).count()),
        };
        vec![
            format!("[model] package_paths ({} entries)", self.scenario.len()),
            var("ROS_PACKAGE_PATH"),
            var("AMENT_PREFIX_PATH"),
            format!("the URDF's folder and its ancestors (none named `{name}` or holding a package.xml of that name)"),
        ]
        .into_iter()
        .chain((name == OWN_PACKAGE).then(|| {
            format!("loopsim's own source tree ({})", env!("CARGO_MANIFEST_DIR"))
        }))
        .collect()
    }
}

/// The `<name>` of the `package.xml` in `dir`, if there is one.
fn package_name(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(dir.join("package.xml")).ok()?;
    let doc = roxmltree::Document::parse(&text).ok()?;
    let name = doc
        .root_element()
        .children()
        .find(|n| n.has_tag_name("name"))?;
    name.text().map(|t| t.trim().to_string())
}

/// The file a `<mesh filename>` names, or every place searched. `package:///NAME/…` (an extra
/// slash, as some exporters write) is read as `package://NAME/…` by the caller's warning.
pub fn resolve(uri: &str, urdf: &Path, paths: &PackagePaths) -> Result<PathBuf, NotFound> {
    let base = urdf.parent().unwrap_or(Path::new("."));
    if let Some(rest) = uri.strip_prefix("package://") {
        let rest = rest.trim_start_matches('/');
        let (name, inner) = rest.split_once('/').unwrap_or((rest, ""));
        let mut searched = Vec::new();
        let mut candidates = paths.roots(name);
        for dir in base.ancestors() {
            if dir.file_name().is_some_and(|f| f == name)
                || package_name(dir).as_deref() == Some(name)
            {
                candidates.push(dir.to_path_buf());
            }
        }
        if name == OWN_PACKAGE {
            candidates.push(PathBuf::from(env!("CARGO_MANIFEST_DIR")));
        }
        for root in candidates {
            let file = root.join(inner);
            if file.is_file() {
                return Ok(file);
            }
            searched.push(file);
        }
        return Err(NotFound {
            searched,
            sources: paths.describe(name),
        });
    }
    let path = uri.strip_prefix("file://").unwrap_or(uri);
    let file = base.join(path);
    if file.is_file() {
        Ok(file)
    } else {
        Err(NotFound {
            searched: vec![file],
            sources: Vec::new(),
        })
    }
}

/// Why a mesh file could not be used.
#[derive(Clone, Debug, PartialEq)]
pub enum MeshError {
    /// The file could not be read or parsed (the reader's message).
    Unreadable(String),
    /// It parsed, but holds no triangle.
    Empty,
    /// A vertex is NaN or infinite.
    NotFinite,
    /// A triangle names a vertex the file does not have.
    BadIndex,
}

impl std::fmt::Display for MeshError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MeshError::Unreadable(e) => write!(f, "cannot be read as STL, COLLADA or OBJ: {e}"),
            MeshError::Empty => write!(f, "holds no triangle"),
            MeshError::NotFinite => write!(f, "has a vertex that is NaN or infinite"),
            MeshError::BadIndex => write!(f, "has a triangle naming a vertex it does not have"),
        }
    }
}

/// One file's parse, done once (the first caller parses; the others wait for it).
type Parsed = Arc<OnceLock<Result<Arc<TriangleMesh>, MeshError>>>;
type Cache = Mutex<HashMap<PathBuf, Parsed>>;

/// The parsed meshes of this process, by canonical path.
fn cache() -> &'static Cache {
    static CACHE: OnceLock<Cache> = OnceLock::new();
    CACHE.get_or_init(|| Mutex::new(HashMap::new()))
}

/// How many times each file was parsed (once at most, however many runs and threads use it).
static PARSES: super::parse_counts::ParseCounts = super::parse_counts::ParseCounts::new();

/// How many mesh files this process has parsed (each once, however many runs use it).
pub fn files_parsed() -> usize {
    PARSES.files()
}

/// How many times this process has parsed the file at `path` (0 or 1: later loads, from any
/// run or thread, share the first parse).
pub fn times_parsed(path: &Path) -> usize {
    PARSES.of(path)
}

/// The mesh in `path`, parsed once per process (a file that changes during a sweep is not
/// re-read): the first caller parses while the others wait for its result, so that runs
/// started together on several threads share one parse.
pub fn load(path: &Path) -> Result<Arc<TriangleMesh>, MeshError> {
    let key = super::parse_counts::ParseCounts::key(path);
    let cell: Parsed = match cache().lock() {
        Ok(mut c) => c.entry(key.clone()).or_default().clone(),
        // A poisoned cache (a panic elsewhere): parse without it.
        Err(_) => Arc::default(),
    };
    cell.get_or_init(|| {
        PARSES.bump(&key);
        parse(&key).map(Arc::new)
    })
    .clone()
}

/// The meshes of a file, concatenated.
struct Merged {
    vertices: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    faces: Vec<[u32; 3]>,
    all_normals: bool,
}

impl Default for Merged {
    fn default() -> Self {
        Self {
            vertices: Vec::new(),
            normals: Vec::new(),
            faces: Vec::new(),
            all_normals: true,
        }
    }
}

/// `<up_axis>` of a COLLADA file: the rotation to z-up, as a map of each vertex.
fn collada_up(bytes: &[u8]) -> fn([f32; 3]) -> [f32; 3] {
    let head = &bytes[..bytes.len().min(4096)];
    let text = String::from_utf8_lossy(head);
    if text.contains("<up_axis>Y_UP</up_axis>") {
        |[x, y, z]| [x, -z, y]
    } else if text.contains("<up_axis>X_UP</up_axis>") {
        |[x, y, z]| [-z, y, x]
    } else {
        |v| v
    }
}

/// Whether `bytes` are a binary STL by their layout (80-byte header, a u32 count n, 50 bytes a
/// triangle: 84 + 50 n bytes in all), as assimp decides it: exporters often begin a binary
/// header with `solid`, which mesh-loader would read as ASCII.
fn is_binary_stl(bytes: &[u8]) -> bool {
    bytes.len() >= 84 && {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        n.checked_mul(50).and_then(|b| b.checked_add(84)) == Some(bytes.len())
    }
}

fn parse(path: &Path) -> Result<TriangleMesh, MeshError> {
    let bytes = std::fs::read(path).map_err(|e| MeshError::Unreadable(e.to_string()))?;
    read(path, bytes)
}

/// The mesh in `bytes`, of the format `path`'s extension (or its content) says; never panics
/// (a reader that fails is an unreadable file).
pub fn read(path: &Path, mut bytes: Vec<u8>) -> Result<TriangleMesh, MeshError> {
    if bytes.starts_with(b"solid") && is_binary_stl(&bytes) {
        bytes[..5].copy_from_slice(b"BINRY");
    }
    // The file's meshes merged here, each one's indices offset by the vertices before it
    // (mesh-loader's own merge offsets by the last face's last index, which misplaces every
    // mesh after the first when that is not the largest index: UR5's upper arm).
    let loader = mesh_loader::Loader::default();
    let scene = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        loader.load_from_slice(&bytes, path)
    }))
    .map_err(|_| MeshError::Unreadable("the reader failed on this file".into()))?
    .map_err(|e| MeshError::Unreadable(e.to_string()))?;
    let is_dae = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("dae"));
    let up = if is_dae { collada_up(&bytes) } else { |v| v };
    let color = scene
        .materials
        .first()
        .and_then(|m| m.color.diffuse)
        .filter(|c| c.iter().all(|v| v.is_finite()));
    let mut mesh = Merged::default();
    for m in scene.meshes {
        let n = m.vertices.len() as u32;
        if m.faces.iter().flatten().any(|&i| i >= n) {
            return Err(MeshError::BadIndex);
        }
        let offset = mesh.vertices.len() as u32;
        mesh.faces
            .extend(m.faces.iter().map(|f| f.map(|i| i + offset)));
        let has_normals = m.normals.len() == m.vertices.len();
        mesh.all_normals &= has_normals;
        if has_normals {
            mesh.normals.extend(m.normals);
        }
        mesh.vertices.extend(m.vertices);
    }
    if mesh.faces.is_empty() {
        return Err(MeshError::Empty);
    }
    if mesh.vertices.iter().flatten().any(|v| !v.is_finite()) {
        return Err(MeshError::NotFinite);
    }
    let normals = if mesh.all_normals && mesh.normals.len() == mesh.vertices.len() {
        mesh.normals.into_iter().map(up).collect()
    } else {
        Vec::new()
    };
    Ok(TriangleMesh {
        vertices: mesh.vertices.into_iter().map(up).collect(),
        normals,
        triangles: mesh.faces,
        color,
    })
}
