// A square floor at height u_floor_y centred on u_floor_center (x, z).
uniform mat4 u_view_projection;
uniform float u_floor_y;
uniform vec2 u_floor_center;
uniform float u_floor_extent;

in vec2 in_corner;   // -1..1

out vec2 v_xz;

void main() {
    v_xz = u_floor_center + in_corner * u_floor_extent;
    gl_Position = u_view_projection * vec4(v_xz.x, u_floor_y, v_xz.y, 1.0);
}
