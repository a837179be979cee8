//! The geometry stage of one posed mesh: vertices to clip space once, back-face culling (or
//! deferral for two-sided meshes), clipping of the triangles that cross a plane, and the
//! hand-over to the sample buffer.

use super::*;

impl Renderer {
    pub(super) fn draw_mesh(&mut self, index: usize, mesh: &crate::face::PosedMesh) {
        let Some(info) = self.geometries.get(mesh.geometry) else { return };
        let Ok(mesh_id) = u32::try_from(index) else { return };
        let mirrored = self.mirrored.get(mesh.instance).copied().unwrap_or(false);
        let has_texture = self.textures.get(mesh.geometry).is_some_and(|t| t.is_some());
        let uvs = info.corner_uvs.as_ref().filter(|_| has_texture);
        let (sw, sh) = (self.buffers.sw as f32, self.buffers.sh as f32);

        // Vertex stage: clip coordinates, outcodes, and the snapped screen position of every
        // vertex inside all planes, once per vertex.
        let scratch = &mut self.scratch;
        let vp = self.view_proj;
        scratch.clip.clear();
        scratch.codes.clear();
        scratch.off_screen.clear();
        scratch.screen.clear();
        for &p in &mesh.positions {
            let c = vp * p.extend(1.0);
            let mut code = outcode(c);
            let screen = if code == 0 {
                project(c, sw, sh).unwrap_or_else(|| {
                    code = CODE_UNPROJECTABLE;
                    ScreenVert::default()
                })
            } else {
                ScreenVert::default()
            };
            scratch.clip.push(c);
            scratch.codes.push(code);
            scratch.off_screen.push(viewport_code(c));
            scratch.screen.push(screen);
        }
        // Normals across creases: one per corner from the current world positions, unless
        // they are those of the last frame.
        let corner_normals: &[[Vec3; 3]] = match &info.crease {
            Some(table) => {
                if scratch.creases.len() <= index {
                    scratch.creases.resize_with(index + 1, CreaseCache::default);
                }
                match scratch.creases.get_mut(index) {
                    Some(cache) => {
                        cache.update(table, &info.triangles, mesh, mirrored, &mut scratch.world, &mut scratch.crease);
                        &cache.normals
                    }
                    None => &[],
                }
            }
            None => &[],
        };
        // The corners of triangle `t`, with its per-corner normals across creases.
        let corners_of = |t: usize, &[v0, v1, v2]: &[u32; 3], [u0, u1, u2]: [Vec2; 3]| {
            let [c0, c1, c2] = [mesh_corner(mesh, v0, u0), mesh_corner(mesh, v1, u1), mesh_corner(mesh, v2, u2)];
            match corner_normals.get(t) {
                Some(&[n0, n1, n2]) => [
                    Corner { nrm: Vec3A::from(n0), ..c0 },
                    Corner { nrm: Vec3A::from(n1), ..c1 },
                    Corner { nrm: Vec3A::from(n2), ..c2 },
                ],
                None => [c0, c1, c2],
            }
        };

        let meta_of = |t: usize| TriMeta {
            geometry: mesh.geometry as u32,
            mesh: mesh_id,
            source: t as u32,
            two_sided: !info.solid,
        };
        for (t, tri) in info.triangles.iter().enumerate() {
            let idx = tri.map(|i| i as usize);
            let (Some(&k0), Some(&k1), Some(&k2)) =
                (scratch.codes.get(idx[0]), scratch.codes.get(idx[1]), scratch.codes.get(idx[2]))
            else {
                continue;
            };
            if k0 & k1 & k2 != 0 {
                continue;
            }
            // Beyond one side of the viewport (inside the guard band, or clipped against it):
            // no sample centre can be inside, so no corner, deferral or setup is needed.
            let (Some(&o0), Some(&o1), Some(&o2)) =
                (scratch.off_screen.get(idx[0]), scratch.off_screen.get(idx[1]), scratch.off_screen.get(idx[2]))
            else {
                continue;
            };
            if o0 & o1 & o2 != 0 {
                continue;
            }
            let corner_uv = uvs.and_then(|u| u.get(t)).copied().unwrap_or([Vec2::ZERO; 3]);
            if (k0 | k1 | k2) == 0 {
                // The common case: no clipping, corners already projected.
                let (Some(&s0), Some(&s1), Some(&s2)) =
                    (scratch.screen.get(idx[0]), scratch.screen.get(idx[1]), scratch.screen.get(idx[2]))
                else {
                    continue;
                };
                let area = orient(s0.x, s0.y, s1.x, s1.y, s2.x, s2.y);
                if area == 0 {
                    continue;
                }
                if (area < 0) == mirrored {
                    // Back face: culled, or drawn in the second pass.
                    if !info.solid {
                        let normals = corners_of(t, tri, corner_uv).map(|c| c.nrm);
                        self.deferred.push(Deferred {
                            screen: [s0, s1, s2],
                            area,
                            mesh: mesh_id,
                            triangle: t as u32,
                            normals,
                        });
                    }
                    continue;
                }
                let corners = corners_of(t, tri, corner_uv);
                self.buffers.push_triangle([s0, s1, s2], area, corners, meta_of(t));
            } else {
                let (Some(&c0), Some(&c1), Some(&c2)) =
                    (scratch.clip.get(idx[0]), scratch.clip.get(idx[1]), scratch.clip.get(idx[2]))
                else {
                    continue;
                };
                let vert = |c: Corner, clip: Vec4| ClipVert { clip, pos: c.pos, nrm: c.nrm, uv: c.uv };
                let [a0, a1, a2] = corners_of(t, tri, corner_uv);
                let verts = [vert(a0, c0), vert(a1, c1), vert(a2, c2)];
                let mut poly = [ClipVert::default(); MAX_CLIP_VERTS];
                let count = clip_polygon(&verts, &mut poly);
                // A fan around the first vertex (nothing when fewer than 3 are left).
                let Some((&first, rest)) = poly.get(..count).and_then(|p| p.split_first()) else { continue };
                for pair in rest.windows(2) {
                    // Always two: `windows(2)`.
                    let &[second, third] = pair else { continue };
                    let piece = [first, second, third];
                    let Some(s) = project_all(&piece, sw, sh) else { continue };
                    let area = orient(s[0].x, s[0].y, s[1].x, s[1].y, s[2].x, s[2].y);
                    if area == 0 || ((area < 0) == mirrored && info.solid) {
                        continue;
                    }
                    let corners = piece.map(|v| Corner { pos: v.pos, nrm: v.nrm, uv: v.uv, vert: NO_VERTEX });
                    self.buffers.push_triangle(s, area, corners, meta_of(t));
                }
            }
        }
    }
}
