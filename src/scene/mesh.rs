//! Triangle-mesh obstacles: STL (binary or ASCII) and Wavefront OBJ files, placed by xyz, rpy and
//! a per-axis scale, with signed distances from parry3d-f64.
//!
//! The sign comes from parry's angle-weighted pseudo-normals (`TriMeshFlags::ORIENTED`), which
//! need a closed, consistently oriented surface; duplicate vertices (every STL repeats them) are
//! merged first, and a mesh whose triangles face inwards (negative enclosed volume) is flipped.
//! An open or non-manifold mesh still gets exact unsigned distances, but its sign is only as
//! good as its orientation.

use super::SceneError;
use nalgebra::Vector3;
use parry3d_f64::math::Vector as PVector;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{TriMesh, TriMeshFlags};
use std::path::Path;

/// A triangle soup: vertices and triangles (indices into `vertices`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TriangleSoup {
    pub vertices: Vec<Vector3<f64>>,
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

/// Reads an STL (binary or ASCII, by content) or OBJ (by the `.obj` extension) file.
pub fn load_mesh_file(path: &Path) -> Result<TriangleSoup, SceneError> {
    let bytes = crate::input_file::read(path).map_err(|e| SceneError::io(path, e))?;
    mesh_from_bytes(&bytes, path)
}

/// [`load_mesh_file`] on bytes held in memory: OBJ when `path` ends in `.obj`, else STL; the
/// soup must have a triangle and finite vertices. `path` is only used in messages.
pub fn mesh_from_bytes(bytes: &[u8], path: &Path) -> Result<TriangleSoup, SceneError> {
    let is_obj = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("obj"));
    let soup = if is_obj {
        parse_obj(bytes).map_err(|m| SceneError::file(path, m))?
    } else {
        parse_stl(bytes).map_err(|m| SceneError::file(path, m))?
    };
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

/// Binary STL when the size matches 84 + 50·n bytes for the declared n triangles, else ASCII.
pub fn parse_stl(bytes: &[u8]) -> Result<TriangleSoup, String> {
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if n.checked_mul(50).and_then(|b| b.checked_add(84)) == Some(bytes.len()) {
            let mut soup = TriangleSoup::default();
            for t in 0..n {
                let rec = &bytes[84 + 50 * t..84 + 50 * (t + 1)];
                let f = |o: usize| {
                    f32::from_le_bytes([rec[o], rec[o + 1], rec[o + 2], rec[o + 3]]) as f64
                };
                let base = soup.vertices.len() as u32;
                for v in 0..3 {
                    let o = 12 + 12 * v;
                    soup.vertices.push(Vector3::new(f(o), f(o + 4), f(o + 8)));
                }
                soup.triangles.push([base, base + 1, base + 2]);
            }
            return Ok(soup);
        }
    }
    let text = std::str::from_utf8(bytes).map_err(|_| {
        "neither a binary STL (size does not match its triangle count) nor ASCII text".to_string()
    })?;
    if !text.trim_start().starts_with("solid") {
        return Err("neither a binary STL (size does not match its triangle count) nor an ASCII STL (no `solid`)".into());
    }
    let mut soup = TriangleSoup::default();
    let mut facet: Vec<Vector3<f64>> = Vec::new();
    for (line_no, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("vertex") => {
                let c: Vec<f64> = words
                    .map(|w| w.parse::<f64>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| format!("line {}: malformed vertex {line:?}", line_no + 1))?;
                if c.len() != 3 {
                    return Err(format!(
                        "line {}: a vertex needs 3 coordinates",
                        line_no + 1
                    ));
                }
                facet.push(Vector3::new(c[0], c[1], c[2]));
            }
            Some("endfacet") => {
                if facet.len() != 3 {
                    return Err(format!(
                        "line {}: a facet has {} vertices, expected 3",
                        line_no + 1,
                        facet.len()
                    ));
                }
                let base = soup.vertices.len() as u32;
                soup.vertices.append(&mut facet);
                soup.triangles.push([base, base + 1, base + 2]);
            }
            _ => {}
        }
    }
    Ok(soup)
}

/// `v x y z` and `f a b c ...` lines (1-based or negative indices, `a/t/n` forms; polygons are
/// fanned into triangles); everything else is ignored.
pub fn parse_obj(bytes: &[u8]) -> Result<TriangleSoup, String> {
    let text = std::str::from_utf8(bytes).map_err(|_| "not a text OBJ file".to_string())?;
    let mut soup = TriangleSoup::default();
    for (line_no, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let c: Vec<f64> = words
                    .take(3)
                    .map(|w| w.parse::<f64>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| format!("line {}: malformed vertex {line:?}", line_no + 1))?;
                if c.len() != 3 {
                    return Err(format!(
                        "line {}: a vertex needs 3 coordinates",
                        line_no + 1
                    ));
                }
                soup.vertices.push(Vector3::new(c[0], c[1], c[2]));
            }
            Some("f") => {
                let n = soup.vertices.len() as i64;
                let idx: Vec<u32> = words
                    .map(|w| {
                        let first = w.split('/').next().unwrap_or("");
                        let i: i64 = first.parse().map_err(|_| {
                            format!("line {}: malformed face index {w:?}", line_no + 1)
                        })?;
                        let zero_based = if i > 0 { i - 1 } else { n + i };
                        if i == 0 || zero_based < 0 || zero_based >= n {
                            return Err(format!(
                                "line {}: face index {i} refers to no vertex ({n} so far)",
                                line_no + 1
                            ));
                        }
                        Ok(zero_based as u32)
                    })
                    .collect::<Result<_, _>>()?;
                if idx.len() < 3 {
                    return Err(format!(
                        "line {}: a face needs at least 3 vertices",
                        line_no + 1
                    ));
                }
                for k in 1..idx.len() - 1 {
                    soup.triangles.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Ok(soup)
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
        assert_eq!(o.triangles, soup.triangles);
        assert!(parse_stl(b"garbage that is not an stl").is_err());
        assert!(parse_obj(b"v 0 0 0\nf 1 2 3\n")
            .unwrap_err()
            .contains("refers to no vertex"));
    }
}
