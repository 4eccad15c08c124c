//! Mesh levels of detail: a mesh split into spatial clusters, each simplified (quadric edge
//! collapse, meshoptimizer's method) to a chain of levels of growing geometric error.
//!
//! The vertices a cluster shares with another are locked at every level, so neighbouring
//! clusters drawn at different levels still meet edge to edge (no cracks). A level's indices
//! point into the mesh's own vertex array, so every level draws with the mesh's vertices.

use glam::Vec3;
use meshopt_rs::simplify::simplify;
use meshopt_rs::vertex::Position;

use crate::scene::mesh::Vertex;

/// Meshes with fewer triangles are drawn whole: simplifying them saves next to nothing.
pub const MIN_TRIANGLES: usize = 512;
/// A cluster holds at most this many triangles of the full mesh.
pub const CLUSTER_TRIANGLES: usize = 4096;
/// Each level's error bound as a fraction of the mesh's extent: the first is a fraction of
/// a millimetre on a building, so it removes what is coplanar and little else.
pub const LEVEL_ERRORS: [f32; 6] = [1e-5, 4e-5, 1.6e-4, 6.4e-4, 2.56e-3, 1.024e-2];

/// One simplified level of a cluster.
#[derive(Clone, Debug)]
pub struct Level {
    /// Triangles, as indices into the mesh's vertices.
    pub indices: Vec<u32>,
    /// Bound on how far the level's surface is from the full mesh's, in the mesh's units
    /// (0 for the cluster's own triangles).
    pub error: f32,
}

/// A part of a mesh and its levels, the full triangles first.
#[derive(Clone, Debug)]
pub struct Cluster {
    /// Bounding sphere of the cluster's vertices, in the mesh's space.
    pub center: Vec3,
    pub radius: f32,
    /// Levels from the full triangles (error 0) to the coarsest; each has fewer triangles.
    pub levels: Vec<Level>,
}

#[derive(Clone, Copy)]
struct P([f32; 3]);

impl Position for P {
    fn pos(&self) -> [f32; 3] {
        self.0
    }
}

fn key(p: [f32; 3]) -> [u32; 3] {
    p.map(|c| if c == 0.0 { 0 } else { c.to_bits() })
}

/// The clusters of a mesh and their levels; empty for a mesh too small to gain from it (or
/// one whose indices do not form triangles of its vertices).
pub fn build(vertices: &[Vertex], indices: &[u32]) -> Vec<Cluster> {
    let tris = indices.len() / 3;
    if tris < MIN_TRIANGLES || !indices.len().is_multiple_of(3) || indices.iter().any(|&i| i as usize >= vertices.len()) {
        return Vec::new();
    }
    let pos = |i: u32| Vec3::from(vertices[i as usize].position);
    let (lo, hi) = indices.iter().fold((Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)), |(lo, hi), &i| (lo.min(pos(i)), hi.max(pos(i))));
    let extent = (hi - lo).max_element();
    if !(extent.is_finite() && extent > 0.0) {
        return Vec::new();
    }
    // Split the triangles at the median of their centroids along the longest axis until
    // each part is small enough.
    let centroid = |t: usize| (pos(indices[3 * t]) + pos(indices[3 * t + 1]) + pos(indices[3 * t + 2])) / 3.0;
    let mut parts: Vec<Vec<usize>> = Vec::new();
    let mut todo = vec![(0..tris).collect::<Vec<usize>>()];
    while let Some(mut part) = todo.pop() {
        if part.len() <= CLUSTER_TRIANGLES {
            parts.push(part);
            continue;
        }
        let (plo, phi) = part.iter().fold((Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)), |(lo, hi), &t| (lo.min(centroid(t)), hi.max(centroid(t))));
        let d = phi - plo;
        let axis = if d.x >= d.y && d.x >= d.z { 0 } else if d.y >= d.z { 1 } else { 2 };
        let mid = part.len() / 2;
        part.select_nth_unstable_by(mid, |&a, &b| centroid(a)[axis].total_cmp(&centroid(b)[axis]));
        let right = part.split_off(mid);
        todo.push(part);
        todo.push(right);
    }
    // A position used by two clusters is on a seam between them: it stays at every level.
    let mut owner: std::collections::HashMap<[u32; 3], usize> = Default::default();
    let mut shared: std::collections::HashSet<[u32; 3]> = Default::default();
    for (c, part) in parts.iter().enumerate() {
        for &t in part {
            for &i in &indices[3 * t..3 * t + 3] {
                let k = key(vertices[i as usize].position);
                if *owner.entry(k).or_insert(c) != c {
                    shared.insert(k);
                }
            }
        }
    }
    parts.iter().map(|part| cluster(vertices, indices, part, &shared, extent)).collect()
}

fn cluster(vertices: &[Vertex], indices: &[u32], part: &[usize], shared: &std::collections::HashSet<[u32; 3]>, extent: f32) -> Cluster {
    let full: Vec<u32> = part.iter().flat_map(|&t| indices[3 * t..3 * t + 3].iter().copied()).collect();
    // The cluster's vertices, renumbered.
    let mut local: std::collections::HashMap<u32, u32> = Default::default();
    let mut global: Vec<u32> = Vec::new();
    let local_indices: Vec<u32> = full
        .iter()
        .map(|&i| {
            *local.entry(i).or_insert_with(|| {
                global.push(i);
                global.len() as u32 - 1
            })
        })
        .collect();
    let mut points: Vec<P> = global.iter().map(|&i| P(vertices[i as usize].position)).collect();
    // The simplifier never moves a vertex with a second, unconnected copy at its position (it
    // cannot tell which side of the seam keeps it): one copy of each shared vertex locks it.
    let locks: Vec<P> = points.iter().filter(|p| shared.contains(&key(p.0))).copied().collect();
    points.extend(locks);
    let (lo, hi) = points.iter().fold((Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)), |(lo, hi), p| (lo.min(Vec3::from(p.0)), hi.max(Vec3::from(p.0))));
    let center = (lo + hi) * 0.5;
    let radius = points.iter().map(|p| Vec3::from(p.0).distance(center)).fold(0.0, f32::max);
    let own_extent = (hi - lo).max_element().max(f32::MIN_POSITIVE);
    let mut levels = vec![Level { indices: full, error: 0.0 }];
    let mut scratch = vec![0u32; local_indices.len()];
    for fraction in LEVEL_ERRORS {
        let error = fraction * extent;
        // The simplifier's error is relative to the extent of the points it is given.
        let n = simplify(&mut scratch, &local_indices, &points, 0, (error / own_extent).min(1.0));
        let fewer = levels.last().is_some_and(|l| n * 5 <= l.indices.len() * 4);
        if fewer && n >= 3 {
            levels.push(Level { indices: scratch[..n].iter().map(|&i| global[i as usize]).collect(), error });
        }
    }
    Cluster { center, radius, levels }
}

/// The coarsest level of `errors` (ascending, the full level's 0 first) whose error is at
/// most `allowed`.
pub fn pick(errors: impl Iterator<Item = f32>, allowed: f32) -> usize {
    errors.enumerate().take_while(|(_, e)| *e <= allowed).last().map_or(0, |(i, _)| i)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rolling heightfield of n × n quads with a flat part, as a terrain is.
    fn terrain(n: u32) -> (Vec<Vertex>, Vec<u32>) {
        let mut v = Vec::new();
        for z in 0..=n {
            for x in 0..=n {
                let (fx, fz) = (x as f32, z as f32);
                let h = if fx < n as f32 * 0.5 { 0.0 } else { (fx * 0.3).sin() * (fz * 0.2).cos() * 2.0 };
                v.push(Vertex { position: [fx, h, fz], ..Default::default() });
            }
        }
        let mut i = Vec::new();
        for z in 0..n {
            for x in 0..n {
                let a = z * (n + 1) + x;
                i.extend([a, a + n + 1, a + 1, a + 1, a + n + 1, a + n + 2]);
            }
        }
        (v, i)
    }

    #[test]
    fn levels_shrink_and_clusters_keep_their_seams() {
        let (v, i) = terrain(128);
        let clusters = build(&v, &i);
        assert!(clusters.len() >= 8, "{} clusters", clusters.len());
        let full: usize = clusters.iter().map(|c| c.levels[0].indices.len()).sum();
        assert_eq!(full, i.len(), "the full levels hold every triangle once");
        for c in &clusters {
            assert!(c.levels.len() >= 2, "every cluster simplifies");
            for w in c.levels.windows(2) {
                assert!(w[1].indices.len() < w[0].indices.len() && w[1].error > w[0].error);
            }
        }
        // The flat half loses almost everything at the first level already.
        let first: usize = clusters.iter().map(|c| c.levels[1].indices.len()).sum();
        assert!(first * 10 < i.len() * 7, "{first} of {}", i.len());
        // Every vertex two clusters share is in every level of both: no cracks between levels.
        let mut users: std::collections::HashMap<u32, Vec<usize>> = Default::default();
        for (k, c) in clusters.iter().enumerate() {
            for &x in &c.levels[0].indices {
                let u = users.entry(x).or_default();
                if !u.contains(&k) {
                    u.push(k);
                }
            }
        }
        for (x, u) in users.iter().filter(|(_, u)| u.len() > 1) {
            for &k in u {
                for l in &clusters[k].levels {
                    assert!(l.indices.contains(x), "seam vertex {x} missing from a level of cluster {k}");
                }
            }
        }
    }

    #[test]
    fn small_or_broken_meshes_are_drawn_whole() {
        let (v, i) = terrain(8);
        assert!(build(&v, &i).is_empty());
        let (v, mut i) = terrain(64);
        i[5] = 1 << 30;
        assert!(build(&v, &i).is_empty(), "an index past the vertices");
    }

    #[test]
    fn the_coarsest_level_within_the_error_is_picked() {
        let e = [0.0, 0.01, 0.1, 1.0];
        assert_eq!(pick(e.into_iter(), 0.0), 0);
        assert_eq!(pick(e.into_iter(), 0.05), 1);
        assert_eq!(pick(e.into_iter(), 5.0), 3);
    }
}
