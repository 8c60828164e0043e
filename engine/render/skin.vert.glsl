// Linear-blend skinning. The loader prepends "#version 330 core" and the #defines
// SKINNING (0/1) and SHADOW (0/1). See docs/rendering.md for the texture layouts.

// RGBA32F, texel (4 * joint + c, row) = column c of that joint's skinning matrix;
// row = u_first_instance + gl_InstanceID, so one draw renders many characters.
uniform sampler2D u_palette;
uniform int u_first_instance;
uniform mat4 u_view_projection;
uniform vec3 u_light_dir;   // direction the key light travels (unit, world)
uniform float u_floor_y;    // floor height (world)

in vec3 in_position;
in vec3 in_normal;
in uvec4 in_joints;
in vec4 in_weights;
in uint in_material;
in vec2 in_uv;

out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
flat out uint v_material;

mat4 joint_matrix(uint joint) {
    int row = u_first_instance + gl_InstanceID;
    int x = int(joint) * 4;
    return mat4(texelFetch(u_palette, ivec2(x, row), 0),
                texelFetch(u_palette, ivec2(x + 1, row), 0),
                texelFetch(u_palette, ivec2(x + 2, row), 0),
                texelFetch(u_palette, ivec2(x + 3, row), 0));
}

void main() {
#if SKINNING
    mat4 skin = in_weights.x * joint_matrix(in_joints.x);
    // Rigid vertices (weight 1 on one joint) skip the other fetches.
    if (in_weights.y > 0.0) {
        skin += in_weights.y * joint_matrix(in_joints.y)
              + in_weights.z * joint_matrix(in_joints.z)
              + in_weights.w * joint_matrix(in_joints.w);
    }
#else
    mat4 skin = mat4(1.0);
#endif
    vec4 world = skin * vec4(in_position, 1.0);
    v_world = world.xyz;
    // Palettes are rigid (rotation + translation), so mat3(skin) transforms normals too.
    v_normal = mat3(skin) * in_normal;
    v_material = in_material;
    v_uv = in_uv;
#if SHADOW
    // Slide the point along the light ray onto the floor plane: a planar shadow.
    world.xyz -= u_light_dir * ((world.y - u_floor_y) / min(u_light_dir.y, -1e-3));
#endif
    gl_Position = u_view_projection * world;
}
