//! Procedural unit meshes: a sphere of radius 1, a cube of half extent 1, a cylinder of radius 1
//! from z = −1 to z = 1 (capped). Counter-clockwise front faces, outward normals.

use bytemuck::{Pod, Zeroable};
use std::f32::consts::{PI, TAU};

/// A vertex: position and normal.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct Vertex {
    /// Position.
    pub position: [f32; 3],
    /// Unit normal.
    pub normal: [f32; 3],
}

/// A UV sphere with `sectors` around and `stacks` from pole to pole.
pub fn sphere(sectors: u32, stacks: u32) -> (Vec<Vertex>, Vec<u32>) {
    let mut vertices = Vec::new();
    for i in 0..=stacks {
        let phi = PI * i as f32 / stacks as f32; // from +z down
        for j in 0..=sectors {
            let theta = TAU * j as f32 / sectors as f32;
            let n = [phi.sin() * theta.cos(), phi.sin() * theta.sin(), phi.cos()];
            vertices.push(Vertex {
                position: n,
                normal: n,
            });
        }
    }
    let mut indices = Vec::new();
    let row = sectors + 1;
    for i in 0..stacks {
        for j in 0..sectors {
            let a = i * row + j;
            let b = a + row;
            // a, b, a+1 and a+1, b, b+1: counter-clockwise seen from outside.
            indices.extend_from_slice(&[a, b, a + 1, a + 1, b, b + 1]);
        }
    }
    (vertices, indices)
}

/// A cube from −1 to 1 with flat faces.
pub fn cube() -> (Vec<Vertex>, Vec<u32>) {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    for axis in 0..3 {
        for sign in [1.0_f32, -1.0] {
            let mut n = [0.0; 3];
            n[axis] = sign;
            // Two tangents so that u × v = n.
            let (u_axis, v_axis) = ((axis + 1) % 3, (axis + 2) % 3);
            let base = vertices.len() as u32;
            for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                let mut p = [0.0; 3];
                p[axis] = sign;
                p[u_axis] = su * sign;
                p[v_axis] = sv;
                vertices.push(Vertex {
                    position: p,
                    normal: n,
                });
            }
            indices.extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
        }
    }
    (vertices, indices)
}

/// A capped cylinder about z with `sectors` around.
pub fn cylinder(sectors: u32) -> (Vec<Vertex>, Vec<u32>) {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    // Side.
    for j in 0..=sectors {
        let theta = TAU * j as f32 / sectors as f32;
        let (c, s) = (theta.cos(), theta.sin());
        for z in [-1.0, 1.0] {
            vertices.push(Vertex {
                position: [c, s, z],
                normal: [c, s, 0.0],
            });
        }
    }
    for j in 0..sectors {
        let a = 2 * j;
        indices.extend_from_slice(&[a, a + 2, a + 1, a + 1, a + 2, a + 3]);
    }
    // Caps.
    for z in [-1.0_f32, 1.0] {
        let centre = vertices.len() as u32;
        vertices.push(Vertex {
            position: [0.0, 0.0, z],
            normal: [0.0, 0.0, z],
        });
        for j in 0..=sectors {
            let theta = TAU * j as f32 / sectors as f32;
            vertices.push(Vertex {
                position: [theta.cos(), theta.sin(), z],
                normal: [0.0, 0.0, z],
            });
        }
        for j in 0..sectors {
            let (a, b) = (centre + 1 + j, centre + 2 + j);
            if z > 0.0 {
                indices.extend_from_slice(&[centre, a, b]);
            } else {
                indices.extend_from_slice(&[centre, b, a]);
            }
        }
    }
    (vertices, indices)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every triangle faces outward: its winding normal agrees with the vertex normals.
    fn outward(mesh: (Vec<Vertex>, Vec<u32>)) {
        let (v, i) = mesh;
        for t in i.chunks(3) {
            let [a, b, c] = [t[0], t[1], t[2]].map(|k| v[k as usize]);
            let e1 = [0, 1, 2].map(|k| b.position[k] - a.position[k]);
            let e2 = [0, 1, 2].map(|k| c.position[k] - a.position[k]);
            let n = [
                e1[1] * e2[2] - e1[2] * e2[1],
                e1[2] * e2[0] - e1[0] * e2[2],
                e1[0] * e2[1] - e1[1] * e2[0],
            ];
            let area = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            if area < 1e-5 {
                continue; // degenerate triangles at the sphere's poles
            }
            let avg: f32 = (0..3)
                .map(|k| n[k] * (a.normal[k] + b.normal[k] + c.normal[k]))
                .sum();
            assert!(avg > 0.0, "inward triangle {t:?}");
        }
    }

    #[test]
    fn meshes_face_outward() {
        // Every division the renderer uses (`MeshKind::build`).
        for (sectors, stacks) in [(24, 16), (16, 10), (12, 8), (8, 6)] {
            outward(sphere(sectors, stacks));
        }
        outward(cube());
        for sectors in [32, 16, 12, 8] {
            outward(cylinder(sectors));
        }
    }
}
