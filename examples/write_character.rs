//! Writes `assets/character/character.glb`, the skinned, animated character
//! the `character` scene and the glTF tests load through Bevy's
//! `AssetServer` (issue 29): the crate's `body:24` mesh (9,008 triangles,
//! its vertices split at the texture seams as exporters split them) in two
//! materials (a textured skin, and a shirt on the torso), skinned to an
//! eleven-joint skeleton with a one-second walk cycle, and beside it a crate of two materials (sides; top and bottom) with the
//! defects exporters leave: a doubled triangle in the sides, a triangle with
//! a repeated corner in the caps.
//!
//! ```sh
//! cargo run --release --example write_character [-- OUT.glb]
//! ```
//!
//! The file is made here, so it is the crate's own (same licence); run
//! again, it is written byte for byte the same.

use bevy_incision::mesh::generate::body_soup_with_parts;
use glam::{DVec3, Quat, Vec3};
use serde_json::{Value, json};
use std::process::ExitCode;

/// Body coordinates (z up, facing +y, metres) to glTF's (y up, facing +z):
/// a rotation, so windings are kept.
fn gltf(p: DVec3) -> Vec3 {
    Vec3::new(-p.x as f32, p.z as f32, p.y as f32)
}

/// The skeleton: name, parent, and the joint's place in body coordinates.
/// Bones run from a joint to its first child (or along the limb).
struct Joint {
    name: &'static str,
    parent: Option<usize>,
    at: DVec3,
    /// The bone's far end, for the skin weights.
    to: DVec3,
}

fn skeleton() -> Vec<Joint> {
    let arm = |s: f64| DVec3::new(s, 0.0, -0.1).normalize();
    let leg = |s: f64| DVec3::new(0.06 * s, 0.0, -1.0).normalize();
    let shoulder = |s: f64| DVec3::new(0.17 * s, 0.0, 1.34);
    let hip = |s: f64| DVec3::new(0.09 * s, 0.0, 0.9);
    let mut j = vec![
        Joint {
            name: "hips",
            parent: None,
            at: DVec3::new(0.0, 0.0, 0.95),
            to: DVec3::new(0.0, 0.0, 1.1),
        },
        Joint {
            name: "spine",
            parent: Some(0),
            at: DVec3::new(0.0, 0.0, 1.1),
            to: DVec3::new(0.0, 0.0, 1.47),
        },
        Joint {
            name: "head",
            parent: Some(1),
            at: DVec3::new(0.0, 0.0, 1.5),
            to: DVec3::new(0.0, 0.0, 1.8),
        },
    ];
    for (side, s) in [("left", 1.0), ("right", -1.0)] {
        let n = j.len();
        let (sh, hp) = (shoulder(s), hip(s));
        j.push(Joint {
            name: if side == "left" {
                "upper_arm.L"
            } else {
                "upper_arm.R"
            },
            parent: Some(1),
            at: sh,
            to: sh + arm(s) * 0.32,
        });
        j.push(Joint {
            name: if side == "left" {
                "forearm.L"
            } else {
                "forearm.R"
            },
            parent: Some(n),
            at: sh + arm(s) * 0.32,
            to: sh + arm(s) * 0.76,
        });
        j.push(Joint {
            name: if side == "left" { "thigh.L" } else { "thigh.R" },
            parent: Some(0),
            at: hp,
            to: hp + leg(s) * 0.45,
        });
        j.push(Joint {
            name: if side == "left" { "shin.L" } else { "shin.R" },
            parent: Some(n + 2),
            at: hp + leg(s) * 0.45,
            to: hp + leg(s) * 0.86,
        });
    }
    j
}

/// The four nearest bones of `p` and their weights (inverse distance to the
/// bone segment, to the eighth power: rigid along a bone, blended at a
/// joint), as glTF's JOINTS_0 and WEIGHTS_0.
fn weights(p: DVec3, joints: &[Joint]) -> ([u16; 4], [f32; 4]) {
    let mut d: Vec<(f64, usize)> = joints
        .iter()
        .enumerate()
        .map(|(k, j)| {
            let ab = j.to - j.at;
            let t = ((p - j.at).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
            ((p - (j.at + ab * t)).length().max(1e-4), k)
        })
        .collect();
    d.sort_by(|a, b| a.0.total_cmp(&b.0));
    let w: Vec<f64> = d.iter().take(4).map(|(x, _)| x.powi(-8)).collect();
    let sum: f64 = w.iter().sum();
    let mut out_j = [0u16; 4];
    let mut out_w = [0f32; 4];
    for k in 0..4 {
        out_j[k] = d[k].1 as u16;
        out_w[k] = (w[k] / sum) as f32;
    }
    // Exactly one in f32, as validators want.
    let rest: f32 = out_w[1..].iter().sum();
    out_w[0] = 1.0 - rest;
    (out_j, out_w)
}

/// A PNG of `w` × `h` RGB pixels, stored uncompressed (deflate's stored
/// blocks): a texture without an image crate.
fn png(w: u32, h: u32, rgb: &[u8]) -> Vec<u8> {
    fn crc32(bytes: &[u8]) -> u32 {
        let mut c = 0xffff_ffffu32;
        for &b in bytes {
            c ^= b as u32;
            for _ in 0..8 {
                c = if c & 1 != 0 {
                    0xedb8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                };
            }
        }
        !c
    }
    let mut raw = Vec::new();
    for row in rgb.chunks_exact(3 * w as usize) {
        raw.push(0);
        raw.extend_from_slice(row);
    }
    let mut z = vec![0x78, 0x01];
    let blocks: Vec<&[u8]> = raw.chunks(65_535).collect();
    for (i, block) in blocks.iter().enumerate() {
        z.push(u8::from(i + 1 == blocks.len()));
        let len = block.len() as u16;
        z.extend(len.to_le_bytes());
        z.extend((!len).to_le_bytes());
        z.extend_from_slice(block);
    }
    let (mut a, mut b) = (1u32, 0u32);
    for &x in &raw {
        a = (a + x as u32) % 65_521;
        b = (b + a) % 65_521;
    }
    z.extend(((b << 16) | a).to_be_bytes());
    let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut chunk = |kind: &[u8], data: &[u8]| {
        out.extend((data.len() as u32).to_be_bytes());
        let mut body = kind.to_vec();
        body.extend_from_slice(data);
        out.extend_from_slice(&body);
        out.extend(crc32(&body).to_be_bytes());
    };
    let mut ihdr = Vec::new();
    ihdr.extend(w.to_be_bytes());
    ihdr.extend(h.to_be_bytes());
    ihdr.extend([8, 2, 0, 0, 0]);
    chunk(b"IHDR", &ihdr);
    chunk(b"IDAT", &z);
    chunk(b"IEND", &[]);
    out
}

/// The skin texture: warm tones, a faint grid of 1/16 of the square (so the
/// charts read), the band of each part a little different.
fn skin_texture() -> Vec<u8> {
    let n = 128u32;
    let mut rgb = Vec::with_capacity((3 * n * n) as usize);
    for y in 0..n {
        for x in 0..n {
            let band = (y * 9 / n) as f32;
            let line = x % 8 == 0 || y % 8 == 0;
            let base = [0.87 - 0.015 * band, 0.66 - 0.01 * band, 0.55];
            let k = if line { 0.9 } else { 1.0 };
            rgb.extend(base.map(|c| (255.0 * c * k) as u8));
        }
    }
    png(n, n, &rgb)
}

/// Growing binary buffer and its views and accessors.
#[derive(Default)]
struct Bin {
    bytes: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Bin {
    fn view(&mut self, data: &[u8], target: Option<u32>) -> usize {
        while !self.bytes.len().is_multiple_of(4) {
            self.bytes.push(0);
        }
        let mut v = json!({"buffer": 0, "byteOffset": self.bytes.len(), "byteLength": data.len()});
        if let Some(t) = target {
            v["target"] = json!(t);
        }
        self.bytes.extend_from_slice(data);
        self.views.push(v);
        self.views.len() - 1
    }

    /// An accessor of a new view; `target` for vertex data (34962) and
    /// indices (34963), none for the rest.
    fn accessor(
        &mut self,
        data: &[u8],
        component: u32,
        count: usize,
        kind: &str,
        target: Option<u32>,
    ) -> usize {
        let view = self.view(data, target);
        self.accessors.push(json!({
            "bufferView": view, "componentType": component, "count": count, "type": kind
        }));
        self.accessors.len() - 1
    }

    fn vec3(&mut self, v: &[Vec3]) -> usize {
        let bytes: Vec<u8> = v
            .iter()
            .flat_map(|p| p.to_array())
            .flat_map(f32::to_le_bytes)
            .collect();
        let a = self.accessor(&bytes, 5126, v.len(), "VEC3", Some(34962));
        let (lo, hi) = v.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), &p| (lo.min(p), hi.max(p)),
        );
        self.accessors[a]["min"] = json!(lo.to_array());
        self.accessors[a]["max"] = json!(hi.to_array());
        a
    }

    fn floats(&mut self, v: &[f32], kind: &str, count: usize, vertex: bool) -> usize {
        let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
        self.accessor(&bytes, 5126, count, kind, vertex.then_some(34962))
    }

    fn indices(&mut self, t: &[[u32; 3]]) -> usize {
        let bytes: Vec<u8> = t.iter().flatten().flat_map(|i| i.to_le_bytes()).collect();
        self.accessor(&bytes, 5125, 3 * t.len(), "SCALAR", Some(34963))
    }
}

/// Area-weighted normals, shared by the vertices at one position (smooth
/// across the seams).
fn normals(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<Vec3> {
    let key = |p: Vec3| p.to_array().map(f32::to_bits);
    let mut sum: std::collections::HashMap<[u32; 3], Vec3> = Default::default();
    for t in triangles {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        let n = (b - a).cross(c - a);
        for p in [a, b, c] {
            *sum.entry(key(p)).or_default() += n;
        }
    }
    positions
        .iter()
        .map(|&p| sum[&key(p)].normalize_or(Vec3::Y))
        .collect()
}

/// A crate's faces: `(corners, normal)` quads of a box of half-size `r`
/// centred on the origin, each with its own four vertices (flat shading, as
/// exporters write a box).
fn box_quads(r: f32) -> Vec<([Vec3; 4], Vec3)> {
    let mut out = Vec::new();
    for axis in 0..3 {
        for s in [-1.0f32, 1.0] {
            let n = Vec3::AXES[axis] * s;
            let (u, v) = (Vec3::AXES[(axis + 1) % 3], Vec3::AXES[(axis + 2) % 3]);
            let (u, v) = if s > 0.0 { (u, v) } else { (v, u) };
            let c = n * r;
            out.push((
                [
                    c - u * r - v * r,
                    c + u * r - v * r,
                    c + u * r + v * r,
                    c - u * r + v * r,
                ],
                n,
            ));
        }
    }
    out
}

/// A primitive of quads: positions, normals, texture coordinates, indices.
fn quad_primitive(bin: &mut Bin, quads: &[([Vec3; 4], Vec3)], extra: &[[u32; 3]]) -> Value {
    let (mut p, mut n, mut uv, mut t) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (corners, normal) in quads {
        let k = p.len() as u32;
        p.extend(corners);
        n.extend([*normal; 4]);
        uv.extend([0.0f32, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0]);
        t.extend([[k, k + 1, k + 2], [k, k + 2, k + 3]]);
    }
    t.extend_from_slice(extra);
    let pa = bin.vec3(&p);
    let na = bin.vec3(&n);
    let ua = bin.floats(&uv, "VEC2", p.len(), true);
    let ia = bin.indices(&t);
    json!({"attributes": {"POSITION": pa, "NORMAL": na, "TEXCOORD_0": ua}, "indices": ia})
}

fn write(out: &str) -> Result<(), String> {
    let mut bin = Bin::default();
    // The body, skinned.
    let (soup, parts) = body_soup_with_parts(24);
    let positions: Vec<Vec3> = soup.positions.iter().map(|&p| gltf(p)).collect();
    let mut uvs = vec![[0.0f32; 2]; positions.len()];
    if let Some(corner_uvs) = &soup.corner_uvs {
        for (t, c) in soup.triangles.iter().zip(corner_uvs) {
            for k in 0..3 {
                uvs[t[k] as usize] = c[k].as_vec2().to_array();
            }
        }
    }
    // Normals over the whole body, smooth across the shirt's edge too.
    let all_normals = normals(&positions, &soup.triangles);
    let joints = skeleton();
    let skin: Vec<([u16; 4], [f32; 4])> = soup
        .positions
        .iter()
        .map(|&p| weights(p, &joints))
        .collect();
    // Two primitives, as an exporter writes a mesh of two materials: the
    // skin (head, arms, hands, legs) and the shirt (the torso, chart 0),
    // each with its own copy of the vertices along the shirt's edge.
    let mut body_primitives = Vec::new();
    for (material, shirt) in [(0, false), (3, true)] {
        let mut index = vec![u32::MAX; positions.len()];
        let mut used: Vec<usize> = Vec::new();
        let triangles: Vec<[u32; 3]> = soup
            .triangles
            .iter()
            .zip(&parts)
            .filter(|&(_, &part)| (part == 0) == shirt)
            .map(|(t, _)| {
                t.map(|i| {
                    let i = i as usize;
                    if index[i] == u32::MAX {
                        index[i] = used.len() as u32;
                        used.push(i);
                    }
                    index[i]
                })
            })
            .collect();
        let p: Vec<Vec3> = used.iter().map(|&i| positions[i]).collect();
        let n: Vec<Vec3> = used.iter().map(|&i| all_normals[i]).collect();
        let uv: Vec<f32> = used.iter().flat_map(|&i| uvs[i]).collect();
        let jv: Vec<u8> = used
            .iter()
            .flat_map(|&i| skin[i].0)
            .flat_map(u16::to_le_bytes)
            .collect();
        let wv: Vec<f32> = used.iter().flat_map(|&i| skin[i].1).collect();
        let pa = bin.vec3(&p);
        let na = bin.vec3(&n);
        let ua = bin.floats(&uv, "VEC2", p.len(), true);
        let ja = bin.accessor(&jv, 5123, p.len(), "VEC4", Some(34962));
        let wa = bin.floats(&wv, "VEC4", p.len(), true);
        let ia = bin.indices(&triangles);
        body_primitives.push(json!({
            "attributes": {"POSITION": pa, "NORMAL": na, "TEXCOORD_0": ua,
                           "JOINTS_0": ja, "WEIGHTS_0": wa},
            "indices": ia, "material": material}));
    }
    // The skeleton's nodes (1 + k for joint k), placed relative to their
    // parents; the inverse bind matrices undo each joint's place.
    let first_joint = 2;
    let mut nodes = vec![
        json!({"name": "character", "children": [1, first_joint]}),
        json!({"name": "body", "mesh": 0, "skin": 0}),
    ];
    let mut ibm = Vec::new();
    for (k, j) in joints.iter().enumerate() {
        let local = match j.parent {
            Some(p) => gltf(j.at) - gltf(joints[p].at),
            None => gltf(j.at),
        };
        let children: Vec<usize> = joints
            .iter()
            .enumerate()
            .filter(|(_, c)| c.parent == Some(k))
            .map(|(c, _)| first_joint + c)
            .collect();
        let mut node = json!({"name": j.name, "translation": local.to_array()});
        if !children.is_empty() {
            node["children"] = json!(children);
        }
        nodes.push(node);
        let m = glam::Mat4::from_translation(-gltf(j.at));
        ibm.extend(m.to_cols_array());
    }
    let ibm_accessor = bin.floats(&ibm, "MAT4", joints.len(), false);
    // The walk: legs swing about x, knees bend, arms swing about y, one
    // second, looped.
    let times: Vec<f32> = (0..=8).map(|k| k as f32 / 8.0).collect();
    let time_accessor = bin.floats(&times, "SCALAR", times.len(), false);
    bin.accessors[time_accessor]["min"] = json!([0.0]);
    bin.accessors[time_accessor]["max"] = json!([1.0]);
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    let swing = |name: &str, phase: f32| -> Vec<Quat> {
        times
            .iter()
            .map(|&t| {
                let s = (std::f32::consts::TAU * t + phase).sin();
                match name {
                    "thigh" => Quat::from_rotation_x(0.45 * s),
                    "shin" => Quat::from_rotation_x(0.6 * (0.5 - 0.5 * s).powi(2)),
                    _ => Quat::from_rotation_y(0.35 * s),
                }
            })
            .collect()
    };
    let animated = [
        ("thigh.L", "thigh", 0.0),
        ("thigh.R", "thigh", std::f32::consts::PI),
        ("shin.L", "shin", 0.0),
        ("shin.R", "shin", std::f32::consts::PI),
        ("upper_arm.L", "arm", std::f32::consts::PI),
        ("upper_arm.R", "arm", std::f32::consts::PI),
    ];
    for (joint, kind, phase) in animated {
        let k = joints
            .iter()
            .position(|j| j.name == joint)
            .ok_or("a joint of the walk")?;
        let q: Vec<f32> = swing(kind, phase)
            .iter()
            .flat_map(|q| q.to_array())
            .collect();
        let out_accessor = bin.floats(&q, "VEC4", times.len(), false);
        samplers.push(
            json!({"input": time_accessor, "output": out_accessor, "interpolation": "LINEAR"}),
        );
        channels.push(json!({"sampler": samplers.len() - 1,
            "target": {"node": first_joint + k, "path": "rotation"}}));
    }
    // The crate beside it: sides and caps, two materials, each with a
    // defect.
    let quads = box_quads(0.2);
    let sides: Vec<_> = quads.iter().filter(|(_, n)| n.y == 0.0).copied().collect();
    let caps: Vec<_> = quads.iter().filter(|(_, n)| n.y != 0.0).copied().collect();
    let sides_prim = quad_primitive(&mut bin, &sides, &[[0, 1, 2]]);
    let caps_prim = quad_primitive(&mut bin, &caps, &[[0, 0, 1]]);
    let crate_node = nodes.len();
    nodes.push(json!({"name": "crate", "mesh": 1, "translation": [0.75, 0.2, 0.25]}));
    nodes[0]["children"]
        .as_array_mut()
        .ok_or("children")?
        .push(json!(crate_node));
    let texture_view = bin.view(&skin_texture(), None);
    let mut sides_prim = sides_prim;
    sides_prim["material"] = json!(1);
    let mut caps_prim = caps_prim;
    caps_prim["material"] = json!(2);
    while !bin.bytes.len().is_multiple_of(4) {
        bin.bytes.push(0);
    }
    let doc = json!({
        "asset": {"version": "2.0", "generator": "bevy_incision examples/write_character.rs"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": nodes,
        "meshes": [
            {"name": "body", "primitives": body_primitives},
            {"name": "crate", "primitives": [sides_prim, caps_prim]},
        ],
        "skins": [{"joints": (0..joints.len()).map(|k| first_joint + k).collect::<Vec<_>>(),
                   "inverseBindMatrices": ibm_accessor, "skeleton": first_joint}],
        "animations": [{"name": "walk", "samplers": samplers, "channels": channels}],
        "materials": [
            {"name": "skin", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0},
             "metallicFactor": 0.0, "roughnessFactor": 0.7}},
            {"name": "wood", "pbrMetallicRoughness": {"baseColorFactor": [0.55, 0.38, 0.2, 1.0],
             "metallicFactor": 0.0, "roughnessFactor": 0.9}},
            {"name": "lid", "pbrMetallicRoughness": {"baseColorFactor": [0.3, 0.42, 0.25, 1.0],
             "metallicFactor": 0.0, "roughnessFactor": 0.9}},
            {"name": "shirt", "pbrMetallicRoughness": {"baseColorFactor": [0.32, 0.42, 0.62, 1.0],
             "metallicFactor": 0.0, "roughnessFactor": 0.8}},
        ],
        "textures": [{"source": 0}],
        "images": [{"bufferView": texture_view, "mimeType": "image/png"}],
        "accessors": bin.accessors,
        "bufferViews": bin.views,
        "buffers": [{"byteLength": bin.bytes.len()}],
    });
    let mut text = doc.to_string().into_bytes();
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    let total = 12 + 8 + text.len() + 8 + bin.bytes.len();
    let mut glb = Vec::with_capacity(total);
    glb.extend(b"glTF");
    glb.extend(2u32.to_le_bytes());
    glb.extend((total as u32).to_le_bytes());
    glb.extend((text.len() as u32).to_le_bytes());
    glb.extend(0x4E4F_534Au32.to_le_bytes());
    glb.extend(&text);
    glb.extend((bin.bytes.len() as u32).to_le_bytes());
    glb.extend(0x004E_4942u32.to_le_bytes());
    glb.extend(&bin.bytes);
    if let Some(dir) = std::path::Path::new(out).parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    std::fs::write(out, &glb).map_err(|e| format!("{out}: {e}"))?;
    println!(
        "wrote {out}: {} bytes, body {} triangles over {} vertices (skin and shirt), {} joints, crate of 2 materials",
        glb.len(),
        soup.triangles.len(),
        positions.len(),
        joints.len()
    );
    Ok(())
}

fn main() -> ExitCode {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "assets/character/character.glb".to_string());
    match write(&out) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("write_character: {e}");
            ExitCode::FAILURE
        }
    }
}
