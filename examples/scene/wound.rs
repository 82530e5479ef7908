//! The look of a wound's walls in the scenes: a dark red, slightly glossy
//! tissue, drawn from both sides, on an entity of its own that the
//! surfaces' `WoundLook` names.

use bevy::prelude::*;

/// The wound walls' material.
pub fn wound_material() -> StandardMaterial {
    StandardMaterial {
        base_color: Color::srgb(0.55, 0.06, 0.07),
        perceptual_roughness: 0.35,
        reflectance: 0.6,
        cull_mode: None,
        double_sided: true,
        ..default()
    }
}

/// An entity that only carries the wound material, for `WoundLook`.
pub fn spawn_wound_look(
    commands: &mut Commands,
    materials: &mut Assets<StandardMaterial>,
) -> Entity {
    commands
        .spawn(MeshMaterial3d(materials.add(wound_material())))
        .id()
}
