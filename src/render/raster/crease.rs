//! Corner normals across creases, kept between frames: recomputed only when a mesh's posed
//! positions differ (bit for bit) from those they were computed from.

use super::*;

/// The crease corner normals of one mesh of the pose, with the key they were computed from.
#[derive(Debug, Default)]
pub(super) struct CreaseCache {
    /// Geometry, mirroring and the exact posed positions of the last computation.
    geometry: usize,
    mirrored: bool,
    positions: Vec<Vec3>,
    /// Whether `normals` belong to the key above.
    valid: bool,
    /// Per triangle, the normal of each corner (world space).
    pub(super) normals: Vec<[Vec3; 3]>,
}

impl CreaseCache {
    /// Bring `normals` up to date for `mesh` (drawn with `table` over `triangles`). Exact: a
    /// pose whose positions differ in any bit from the last one recomputes them, so an
    /// unchanged pose (a still frame, a body the face animation does not move) costs one
    /// comparison instead of the face normals, slot sums and normalisations.
    pub(super) fn update(
        &mut self,
        table: &CreaseTable,
        triangles: &[[u32; 3]],
        mesh: &crate::face::PosedMesh,
        mirrored: bool,
        world: &mut Vec<Vec3A>,
        scratch: &mut CreaseScratch,
    ) {
        if self.valid
            && self.geometry == mesh.geometry
            && self.mirrored == mirrored
            && same_bits(&self.positions, &mesh.positions)
        {
            return;
        }
        // A mirroring instance transform turns the world winding around, hence the sign.
        world.clear();
        world.extend(mesh.positions.iter().map(|&p| Vec3A::from(p)));
        let sign = if mirrored { -1.0 } else { 1.0 };
        table.corner_normals(world, triangles, scratch, |n| Vec3::from(n) * sign, &mut self.normals);
        self.geometry = mesh.geometry;
        self.mirrored = mirrored;
        self.positions.clear();
        self.positions.extend_from_slice(&mesh.positions);
        self.valid = true;
    }
}

/// Whether two position lists are identical bit for bit (`==` on floats would take -0 for
/// +0 and refuse NaN). Compared in blocks of 64 points without an exit inside a block, so
/// the inner loop vectorises.
pub(super) fn same_bits(a: &[Vec3], b: &[Vec3]) -> bool {
    const BLOCK: usize = 64;
    a.len() == b.len()
        && a.chunks(BLOCK).zip(b.chunks(BLOCK)).all(|(x, y)| {
            x.iter().zip(y).fold(0u32, |acc, (p, q)| {
                acc | (p.x.to_bits() ^ q.x.to_bits())
                    | (p.y.to_bits() ^ q.y.to_bits())
                    | (p.z.to_bits() ^ q.z.to_bits())
            }) == 0
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::{neutral_pose, synthetic};

    /// -0 and +0 differ, a NaN equals itself, lengths and a change in the last block count.
    #[test]
    fn same_bits_is_bitwise() {
        let a: Vec<Vec3> = (0..130).map(|i| Vec3::new(i as f32, 0.0, f32::NAN)).collect();
        assert!(same_bits(&a, &a.clone()));
        let mut b = a.clone();
        b[129].y = -0.0;
        assert!(!same_bits(&a, &b));
        assert!(!same_bits(&a, &a[..129]));
        assert!(same_bits(&[], &[]));
    }

    /// The cached normals are always those a fresh computation gives for the current
    /// positions: unchanged, moved, moved back, mirrored.
    #[test]
    fn cached_normals_follow_the_pose() {
        let avatar = synthetic::avatar(&synthetic::Options::default());
        let pose = neutral_pose(&avatar);
        let (gi, g) = avatar.geometries.iter().enumerate().find(|(_, g)| g.name == "Mouth").expect("mouth");
        let table = crease_table(g).expect("creases");
        let mesh = pose.meshes.iter().find(|m| m.geometry == gi).expect("a mouth mesh").clone();
        let fresh = |m: &crate::face::PosedMesh, mirrored: bool| {
            let world: Vec<Vec3A> = m.positions.iter().map(|&p| Vec3A::from(p)).collect();
            let sign = if mirrored { -1.0 } else { 1.0 };
            let mut out = Vec::new();
            table.corner_normals(
                &world,
                &g.triangles,
                &mut CreaseScratch::default(),
                |n| Vec3::from(n) * sign,
                &mut out,
            );
            out
        };
        let mut moved = mesh.clone();
        let turn = glam::Quat::from_rotation_y(0.4);
        for p in &mut moved.positions {
            *p = turn * *p;
        }
        let (mut cache, mut world, mut scratch) = (CreaseCache::default(), Vec::new(), CreaseScratch::default());
        for (m, mirrored) in [(&mesh, false), (&mesh, false), (&moved, false), (&mesh, false), (&mesh, true)] {
            cache.update(&table, &g.triangles, m, mirrored, &mut world, &mut scratch);
            assert_eq!(cache.normals, fresh(m, mirrored));
        }
        assert_ne!(fresh(&moved, false), fresh(&mesh, false), "the turn changes the normals");
    }

    /// A renderer that drew another pose before draws a pose exactly as a new one does.
    #[test]
    fn a_changed_pose_renders_as_from_scratch() {
        let avatar = synthetic::avatar(&synthetic::Options::default());
        let neutral = neutral_pose(&avatar);
        let mut turned = neutral.clone();
        let turn = glam::Quat::from_rotation_y(0.3);
        for m in &mut turned.meshes {
            for p in &mut m.positions {
                *p = turn * *p;
            }
        }
        let opts = RenderOptions { width: 96, height: 72, ..RenderOptions::default() };
        let mut r = Renderer::new(&avatar, opts.clone()).expect("renderer");
        let first = r.render(&neutral);
        let again = r.render(&neutral);
        let after = r.render(&turned);
        let mut fresh = Renderer::new(&avatar, opts).expect("renderer");
        assert_eq!(first, again);
        assert_eq!(after, fresh.render(&turned));
        assert_ne!(first, after, "the turn shows");
    }
}
