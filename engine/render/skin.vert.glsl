// Linear-blend skinning. The loader prepends "#version 330 core", the #defines SKINNING (0/1),
// SHADOW (0/1) and PER_VERTEX (0/1: light the vertex here, for the coarser levels of detail),
// and for the lit programs light.glsl. See docs/rendering.md for the texture layouts.

// RGBA32F, texel (4 * joint + c, row) = row c of that joint's skinning matrix;
// row = u_first_instance + gl_InstanceID, so one draw renders many characters.
uniform sampler2D u_palette;
uniform sampler2D u_materials;   // RGBA32F, 4 texels per material (see lit.frag.glsl)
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
// The vertex's material, fetched here once per vertex rather than per fragment (on llvmpipe a
// fragment's four texel fetches cost more than the lighting): same values, flat.
flat out vec4 v_diffuse;
flat out vec4 v_specular;
flat out vec4 v_emissive;
flat out vec4 v_kind;
#if PER_VERTEX
out vec3 v_light;
out vec3 v_highlight;
#endif

mat4 joint_matrix(uint joint) {
    int row = u_first_instance + gl_InstanceID;
    int x = int(joint) * 4;
    // the texels are the matrix's rows (numpy's row-major blocks as they are)
    return transpose(mat4(texelFetch(u_palette, ivec2(x, row), 0),
                          texelFetch(u_palette, ivec2(x + 1, row), 0),
                          texelFetch(u_palette, ivec2(x + 2, row), 0),
                          texelFetch(u_palette, ivec2(x + 3, row), 0)));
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
#if !SHADOW
    int m = int(in_material);
    v_diffuse = texelFetch(u_materials, ivec2(0, m), 0);
    v_specular = texelFetch(u_materials, ivec2(1, m), 0);
    v_emissive = texelFetch(u_materials, ivec2(2, m), 0);
    v_kind = texelFetch(u_materials, ivec2(3, m), 0);
#endif
#if PER_VERTEX
    lighting(v_normal, v_world, v_diffuse, v_specular, v_light, v_highlight);
#endif
    v_uv = in_uv;
#if SHADOW
    // Slide the point along the light ray onto the floor plane: a planar shadow.
    world.xyz -= u_light_dir * ((world.y - u_floor_y) / min(u_light_dir.y, -1e-3));
#endif
    gl_Position = u_view_projection * world;
}
