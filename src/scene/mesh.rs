//! Triangle meshes: STL (binary or ASCII), Wavefront OBJ and COLLADA (.dae) files, read through
//! the `mesh-loader` crate, for scene obstacles (placed by xyz, rpy and a per-axis scale, with
//! signed distances from parry3d-f64) and URDF collision geometry.
//!
//! The sign comes from parry's angle-weighted pseudo-normals (`TriMeshFlags::ORIENTED`), which
//! need a closed, consistently oriented surface; duplicate vertices (every STL repeats them) are
//! merged first, and a mesh whose triangles face inwards (negative enclosed volume) is flipped.
//! An open or non-manifold mesh still gets exact unsigned distances, but its sign is only as
//! good as its orientation.
//!
//! COLLADA: vertices come out in metres (the document's `<unit meter="...">` applied, by clamp:
//! see [`parse_collada`]) with each visual-scene node's transform applied (by `mesh-loader`).
//! `<up_axis>` is not applied, by the crate nor by clamp, on purpose: ROS tools (RViz, MoveIt's
//! geometric_shapes, Gazebo) ignore it for robot meshes, descriptions are authored for that, and
//! honouring it would turn a Z_UP mesh away from where every ROS tool shows it.

use super::SceneError;
use nalgebra::Vector3;
use parry3d_f64::math::Vector as PVector;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{TriMesh, TriMeshFlags};
use std::path::Path;

/// A triangle soup: vertices and triangles (indices into `vertices`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TriangleSoup {
    /// The vertices, metres.
    pub vertices: Vec<Vector3<f64>>,
    /// Three indices into `vertices` per triangle.
    pub triangles: Vec<[u32; 3]>,
}

/// A mesh obstacle in world coordinates, ready for distance queries.
#[derive(Clone)]
pub struct MeshObstacle {
    mesh: TriMesh,
    lower: Vector3<f64>,
    upper: Vector3<f64>,
}

impl std::fmt::Debug for MeshObstacle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MeshObstacle")
            .field("triangles", &self.mesh.indices().len())
            .field("lower", &self.lower.as_slice())
            .field("upper", &self.upper.as_slice())
            .finish()
    }
}

/// The mesh file formats clamp reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    /// `.stl`: binary or ASCII, told apart by content.
    Stl,
    /// `.obj`: Wavefront OBJ (geometry only; `mtllib` material files are not read).
    Obj,
    /// `.dae`: COLLADA.
    Collada,
}

/// What [`mesh_format`] says of a file name that names no format clamp reads.
pub const SUPPORTED_MESH_FORMATS: &str = "STL (.stl), Wavefront OBJ (.obj) and COLLADA (.dae)";

/// The format of a mesh file by its extension (any case): `Ok(None)` when the name has no
/// extension (its content then decides: COLLADA if it says `<COLLADA`, else STL), `Err` with a
/// one-line reason for any other extension.
pub fn mesh_format(path: &Path) -> Result<Option<MeshFormat>, String> {
    let Some(ext) = path.extension() else {
        return Ok(None);
    };
    let ext = ext.to_string_lossy();
    match ext.to_ascii_lowercase().as_str() {
        "stl" => Ok(Some(MeshFormat::Stl)),
        "obj" => Ok(Some(MeshFormat::Obj)),
        "dae" => Ok(Some(MeshFormat::Collada)),
        _ => Err(format!(
            "mesh format \".{ext}\" is not supported; clamp reads {SUPPORTED_MESH_FORMATS}"
        )),
    }
}

/// Reads a mesh file: STL, OBJ or COLLADA by its extension (see [`mesh_format`]). A file of an
/// unsupported format is refused before it is read.
pub fn load_mesh_file(path: &Path) -> Result<TriangleSoup, SceneError> {
    mesh_format(path).map_err(|m| SceneError::file(path, m))?;
    let bytes = crate::input_file::read(path).map_err(|e| SceneError::io(path, e))?;
    mesh_from_bytes(&bytes, path)
}

/// [`load_mesh_file`] on bytes held in memory, the format from `path`'s extension; the soup must
/// have a triangle and finite vertices. `path` is only used for the format and in messages.
pub fn mesh_from_bytes(bytes: &[u8], path: &Path) -> Result<TriangleSoup, SceneError> {
    let format = mesh_format(path).map_err(|m| SceneError::file(path, m))?;
    let format = format.unwrap_or_else(|| {
        let head = &bytes[..bytes.len().min(1024)];
        if head.windows(8).any(|w| w == b"<COLLADA") {
            MeshFormat::Collada
        } else {
            MeshFormat::Stl
        }
    });
    let soup = match format {
        MeshFormat::Stl => parse_stl(bytes),
        MeshFormat::Obj => parse_obj(bytes),
        MeshFormat::Collada => parse_collada(bytes),
    }
    .map_err(|m| SceneError::file(path, m))?;
    if soup.triangles.is_empty() {
        return Err(SceneError::file(path, "the mesh has no triangles"));
    }
    if let Some(v) = soup
        .vertices
        .iter()
        .find(|v| !v.iter().all(|c| c.is_finite()))
    {
        return Err(SceneError::file(
            path,
            format!("vertex {:?} is not finite", v.as_slice()),
        ));
    }
    Ok(soup)
}

/// The triangles of every mesh of a `mesh-loader` scene, in one soup. Parsing runs under
/// `catch_unwind`: the crate's COLLADA reader panics on some inconsistent index streams instead of
/// failing, and a malformed file must be an error, not a crash. Its messages name no path
/// (none is passed in), so callers add the path once.
fn soup_from_scene(
    format: &str,
    parse: impl FnOnce() -> std::io::Result<mesh_loader::Scene> + std::panic::UnwindSafe,
) -> Result<TriangleSoup, String> {
    let scene = std::panic::catch_unwind(parse)
        .map_err(|_| format!("not a readable {format} file (the reader gave up on it)"))?
        .map_err(|e| format!("not a valid {format} file: {e}"))?;
    let mut soup = TriangleSoup::default();
    for mesh in &scene.meshes {
        let base = soup.vertices.len();
        let n = mesh.vertices.len();
        soup.vertices.extend(
            mesh.vertices
                .iter()
                .map(|v| Vector3::new(v[0] as f64, v[1] as f64, v[2] as f64)),
        );
        for face in &mesh.faces {
            if let Some(i) = face.iter().find(|&&i| i as usize >= n) {
                return Err(format!(
                    "mesh {:?}: a face refers to vertex {i}, beyond its {n} vertices",
                    mesh.name
                ));
            }
            let at = |k: usize| (base + face[k] as usize) as u32;
            soup.triangles.push([at(0), at(1), at(2)]);
        }
    }
    Ok(soup)
}

/// Binary or ASCII STL (by content), through `mesh-loader`.
pub fn parse_stl(bytes: &[u8]) -> Result<TriangleSoup, String> {
    soup_from_scene("STL", || mesh_loader::stl::from_slice(bytes))
}

/// Wavefront OBJ through `mesh-loader`: `v` and `f` lines (1-based or negative indices, `a/t/n`
/// forms, polygons triangulated); material libraries are not read.
pub fn parse_obj(bytes: &[u8]) -> Result<TriangleSoup, String> {
    soup_from_scene("OBJ", || {
        mesh_loader::obj::from_slice(bytes, None, |_: &Path| -> std::io::Result<Vec<u8>> {
            Err(std::io::ErrorKind::Unsupported.into())
        })
    })
}

/// COLLADA through `mesh-loader`, in metres (`<unit>` applied), node transforms applied and
/// `<up_axis>` ignored (see the module notes).
///
/// mesh-loader 0.1 scales the vertices by `<unit meter>` but composes that scale after the
/// scene nodes' transforms, so their translations stay in the document's units (a millimetre
/// file with a node moved by 100 mm comes out 100 m off). clamp therefore reads the unit itself,
/// has the crate read the document as if it were in metres (`meter="1"`), and scales the result.
pub fn parse_collada(bytes: &[u8]) -> Result<TriangleSoup, String> {
    let Ok(text) = std::str::from_utf8(bytes) else {
        // UTF-16 and the like: the crate decodes those itself (and applies its own unit).
        return soup_from_scene("COLLADA", || mesh_loader::collada::from_slice(bytes));
    };
    let (text, unit) = match collada_unit(text)? {
        Some((range, unit)) => (
            std::borrow::Cow::Owned(format!("{}1{}", &text[..range.start], &text[range.end..])),
            unit,
        ),
        None => (std::borrow::Cow::Borrowed(text), 1.0),
    };
    let mut soup = soup_from_scene("COLLADA", || mesh_loader::collada::from_str(&text))?;
    for v in &mut soup.vertices {
        *v *= unit;
    }
    Ok(soup)
}

/// The document's `<asset><unit meter="...">`: the byte range of the attribute's value and the
/// metres it stands for; `None` when the document gives no unit (metres).
fn collada_unit(text: &str) -> Result<Option<(std::ops::Range<usize>, f64)>, String> {
    let doc =
        roxmltree::Document::parse(text).map_err(|e| format!("not a valid COLLADA file: {e}"))?;
    let named =
        |n: &roxmltree::Node<'_, '_>, name: &str| n.is_element() && n.tag_name().name() == name;
    let root = doc.root_element();
    if !named(&root, "COLLADA") {
        return Err("not a valid COLLADA file: the root element is not <COLLADA>".into());
    }
    let Some(asset) = root.children().find(|n| named(n, "asset")) else {
        return Ok(None);
    };
    let Some(unit) = asset.children().find(|n| named(n, "unit")) else {
        return Ok(None);
    };
    let Some(meter) = unit.attribute_node("meter") else {
        return Ok(None);
    };
    let value = meter.value().trim().replace(',', ".");
    match value.parse::<f64>() {
        Ok(m) if m.is_finite() && m > 0.0 => Ok(Some((meter.range_value(), m))),
        _ => Err(format!(
            "not a valid COLLADA file: <unit meter=\"{}\"> is not a positive length",
            meter.value()
        )),
    }
}

impl MeshObstacle {
    /// Places `soup` in the world: p = xyz + R(rpy)·(scale ⊙ v). `scale` must be positive.
    pub fn new(
        soup: &TriangleSoup,
        xyz: Vector3<f64>,
        rpy: [f64; 3],
        scale: Vector3<f64>,
    ) -> Result<Self, String> {
        if !scale.iter().all(|s| *s > 0.0 && s.is_finite()) {
            return Err(format!(
                "scale {:?} must be positive and finite",
                scale.as_slice()
            ));
        }
        if !xyz.iter().chain(rpy.iter()).all(|v| v.is_finite()) {
            return Err("xyz and rpy must be finite".into());
        }
        let rotation = super::primitives::rotation_from_rpy(rpy);
        let world: Vec<Vector3<f64>> = soup
            .vertices
            .iter()
            .map(|v| xyz + rotation * v.component_mul(&scale))
            .collect();
        let n = world.len() as u32;
        if let Some(t) = soup.triangles.iter().find(|t| t.iter().any(|&i| i >= n)) {
            return Err(format!("triangle {t:?} refers to a vertex beyond {n}"));
        }
        // Orient outwards: the enclosed volume (divergence theorem) must be positive.
        let volume: f64 = soup
            .triangles
            .iter()
            .map(|t| {
                let (a, b, c) = (
                    world[t[0] as usize],
                    world[t[1] as usize],
                    world[t[2] as usize],
                );
                a.dot(&b.cross(&c)) / 6.0
            })
            .sum();
        let triangles: Vec<[u32; 3]> = if volume < 0.0 {
            soup.triangles.iter().map(|t| [t[0], t[2], t[1]]).collect()
        } else {
            soup.triangles.clone()
        };
        let mut lower = Vector3::repeat(f64::INFINITY);
        let mut upper = Vector3::repeat(f64::NEG_INFINITY);
        for v in &world {
            lower = lower.inf(v);
            upper = upper.sup(v);
        }
        let vertices: Vec<PVector> = world.iter().map(|v| PVector::new(v.x, v.y, v.z)).collect();
        let mesh = TriMesh::with_flags(
            vertices,
            triangles,
            TriMeshFlags::ORIENTED
                | TriMeshFlags::MERGE_DUPLICATE_VERTICES
                | TriMeshFlags::DELETE_DEGENERATE_TRIANGLES,
        )
        .map_err(|e| format!("not a usable triangle mesh: {e:?}"))?;
        Ok(MeshObstacle { mesh, lower, upper })
    }

    /// Signed distance from `p` to the surface, negative inside.
    pub fn signed_distance(&self, p: &Vector3<f64>) -> f64 {
        let q = PVector::new(p.x, p.y, p.z);
        let proj = self.mesh.project_local_point(q, false);
        let d = (proj.point - q).length();
        if proj.is_inside {
            -d
        } else {
            d
        }
    }

    /// The signed distance if it is below `bound` (> 0); `None` when the surface is farther
    /// than `bound` from an outside point, which lets a union skip far meshes cheaply.
    pub fn signed_distance_below(&self, p: &Vector3<f64>, bound: f64) -> Option<f64> {
        let q = PVector::new(p.x, p.y, p.z);
        let proj = self
            .mesh
            .project_local_point_with_max_dist(q, false, bound)?;
        let d = (proj.point - q).length();
        Some(if proj.is_inside { -d } else { d })
    }

    /// The placed mesh as parry holds it (outward-oriented, world coordinates).
    pub fn trimesh(&self) -> &TriMesh {
        &self.mesh
    }

    /// The placed mesh's world vertices and triangles, for other collision libraries.
    pub fn world_triangles(&self) -> (Vec<Vector3<f64>>, Vec<[u32; 3]>) {
        let vertices = self
            .mesh
            .vertices()
            .iter()
            .map(|v| Vector3::new(v.x, v.y, v.z))
            .collect();
        (vertices, self.mesh.indices().to_vec())
    }

    /// Axis-aligned bounds (min, max) of the placed mesh.
    pub fn bounds(&self) -> (Vector3<f64>, Vector3<f64>) {
        (self.lower, self.upper)
    }
}

/// A closed axis-aligned box of full side lengths `size` centred at the origin, as triangles
/// facing outwards (used by tests and examples).
pub fn box_soup(size: Vector3<f64>) -> TriangleSoup {
    let h = size / 2.0;
    let vertices: Vec<Vector3<f64>> = (0..8)
        .map(|i| {
            Vector3::new(
                if i & 1 == 0 { -h.x } else { h.x },
                if i & 2 == 0 { -h.y } else { h.y },
                if i & 4 == 0 { -h.z } else { h.z },
            )
        })
        .collect();
    let triangles = vec![
        [0, 2, 1],
        [1, 2, 3], // z−
        [4, 5, 6],
        [5, 7, 6], // z+
        [0, 1, 4],
        [1, 5, 4], // y−
        [2, 6, 3],
        [3, 6, 7], // y+
        [0, 4, 2],
        [2, 4, 6], // x−
        [1, 3, 5],
        [3, 7, 5], // x+
    ];
    TriangleSoup {
        vertices,
        triangles,
    }
}

/// Binary STL bytes of a triangle soup (f32 coordinates, zero normals).
pub fn to_binary_stl(soup: &TriangleSoup) -> Vec<u8> {
    let mut out = vec![0u8; 80];
    out.extend_from_slice(&(soup.triangles.len() as u32).to_le_bytes());
    for t in &soup.triangles {
        out.extend_from_slice(&[0u8; 12]);
        for &i in t {
            for c in soup.vertices[i as usize].iter() {
                out.extend_from_slice(&(*c as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&[0u8; 2]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::primitives::Primitive;

    #[test]
    fn mesh_box_distance_matches_the_analytic_box_inside_and_out() {
        let size = Vector3::new(0.4, 0.3, 0.2);
        let xyz = Vector3::new(0.1, -0.2, 0.3);
        let rpy = [0.2, -0.4, 0.7];
        for flip in [false, true] {
            let mut soup = box_soup(size);
            if flip {
                for t in &mut soup.triangles {
                    t.swap(1, 2);
                }
            }
            let mesh = MeshObstacle::new(&soup, xyz, rpy, Vector3::repeat(1.0)).unwrap();
            let exact = Primitive::cuboid(xyz, size, rpy);
            let mut seed = 3u64;
            for _ in 0..500 {
                let mut r = || {
                    seed = seed
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
                };
                let p = xyz + Vector3::new(r(), r(), r()) * 0.8;
                let (a, b) = (mesh.signed_distance(&p), exact.signed_distance(&p));
                assert!(
                    (a - b).abs() < 1e-12,
                    "at {p:?}: mesh {a}, box {b}, flipped {flip}"
                );
            }
        }
    }

    #[test]
    fn stl_binary_and_ascii_and_obj_parse_to_the_same_triangles() {
        let soup = box_soup(Vector3::new(1.0, 2.0, 3.0));
        let bin = parse_stl(&to_binary_stl(&soup)).unwrap();
        assert_eq!(bin.triangles.len(), 12);
        let mut ascii = String::from("solid cube\n");
        let mut obj = String::new();
        for v in &soup.vertices {
            obj += &format!("v {} {} {}\n", v.x, v.y, v.z);
        }
        for t in &soup.triangles {
            ascii += "facet normal 0 0 0\nouter loop\n";
            for &i in t {
                let v = soup.vertices[i as usize];
                ascii += &format!("vertex {} {} {}\n", v.x, v.y, v.z);
            }
            ascii += "endloop\nendfacet\n";
            obj += &format!("f {}/1 {} -{}\n", t[0] + 1, t[1] + 1, 8 - t[2]);
        }
        ascii += "endsolid cube\n";
        let a = parse_stl(ascii.as_bytes()).unwrap();
        let o = parse_obj(obj.as_bytes()).unwrap();
        assert_eq!(a, bin);
        // The reader gives every face corner a vertex of its own: compare the corners.
        let corners = |s: &TriangleSoup| -> Vec<[Vector3<f64>; 3]> {
            s.triangles
                .iter()
                .map(|t| t.map(|i| s.vertices[i as usize]))
                .collect()
        };
        assert_eq!(corners(&o), corners(&soup));
        assert_eq!(corners(&bin), corners(&soup));
        assert!(parse_stl(b"garbage that is not an stl").is_err());
        let bad = parse_obj(b"v 0 0 0\nf 1 2 3\n").unwrap_err();
        assert!(bad.contains("not a valid OBJ"), "{bad}");
    }

    /// One triangle in millimetres, under a node translated by 100 mm, in a Y_UP document.
    pub(crate) const COLLADA_MM: &str = r##"<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="millimeter" meter="0.001"/><up_axis>Y_UP</up_axis></asset>
  <library_geometries>
    <geometry id="tri" name="tri"><mesh>
      <source id="tri-positions">
        <float_array id="tri-positions-array" count="9">0 0 0 1000 0 0 0 2000 500</float_array>
        <technique_common><accessor source="#tri-positions-array" count="3" stride="3">
          <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common>
      </source>
      <vertices id="tri-vertices"><input semantic="POSITION" source="#tri-positions"/></vertices>
      <triangles count="1"><input semantic="VERTEX" source="#tri-vertices" offset="0"/><p>0 1 2</p></triangles>
    </mesh></geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="Scene" name="Scene">
      <node id="part" name="part"><translate>100 0 0</translate><instance_geometry url="#tri"/></node>
    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#Scene"/></scene>
</COLLADA>
"##;

    #[test]
    fn collada_comes_in_metres_with_node_transforms_and_its_up_axis_ignored() {
        let soup = mesh_from_bytes(COLLADA_MM.as_bytes(), Path::new("part.DAE")).unwrap();
        assert_eq!(soup.triangles.len(), 1);
        let want = [
            Vector3::new(0.1, 0.0, 0.0),
            Vector3::new(1.1, 0.0, 0.0),
            Vector3::new(0.1, 2.0, 0.5),
        ];
        for (v, w) in soup.vertices.iter().zip(want) {
            assert!((v - w).norm() < 1e-6, "{v:?} != {w:?}");
        }
        // No extension: the content says COLLADA.
        let same = mesh_from_bytes(COLLADA_MM.as_bytes(), Path::new("part")).unwrap();
        assert_eq!(same, soup);
        let broken = COLLADA_MM.replace("</COLLADA>", "");
        let err = mesh_from_bytes(broken.as_bytes(), Path::new("p.dae"))
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("p.dae: not a valid COLLADA file"), "{err}");
        assert_eq!(err.matches("p.dae").count(), 1, "{err}");
    }

    #[test]
    fn other_formats_are_one_line_naming_the_format_and_the_path_once() {
        let path = Path::new("/no/such/dir/part.ply");
        let err = load_mesh_file(path).unwrap_err().to_string();
        assert_eq!(
            err,
            "/no/such/dir/part.ply: mesh format \".ply\" is not supported; clamp reads STL \
             (.stl), Wavefront OBJ (.obj) and COLLADA (.dae)"
        );
        assert_eq!(mesh_format(Path::new("a.Stl")), Ok(Some(MeshFormat::Stl)));
        assert_eq!(mesh_format(Path::new("a.OBJ")), Ok(Some(MeshFormat::Obj)));
        assert_eq!(mesh_format(Path::new("a")), Ok(None));
    }
}
