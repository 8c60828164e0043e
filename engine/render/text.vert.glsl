// Text quads in pixels (origin top-left, y down) -> clip space.
uniform vec2 u_viewport;

in vec2 in_pixel;
in vec2 in_uv;      // v measured downward from the atlas image's top row
in vec4 in_color;

out vec2 v_uv;
out vec4 v_color;

void main() {
    v_uv = vec2(in_uv.x, 1.0 - in_uv.y);   // the atlas was uploaded bottom row first
    v_color = in_color;
    gl_Position = vec4(in_pixel.x / u_viewport.x * 2.0 - 1.0,
                       1.0 - in_pixel.y / u_viewport.y * 2.0, 0.0, 1.0);
}
