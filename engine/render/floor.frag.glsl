// A checkerboard that fades into the background with distance, darkened by the shadow mask.
uniform vec2 u_floor_center;
uniform float u_floor_extent;
uniform float u_tile;           // checker square size (world units)
uniform vec3 u_background;
uniform sampler2D u_shadow_mask;
uniform vec2 u_viewport;        // pixels
uniform float u_shadow_strength;

in vec2 v_xz;

out vec4 f_color;

const vec3 LIGHT_TILE = vec3(0.72, 0.72, 0.7);
const vec3 DARK_TILE = vec3(0.56, 0.56, 0.55);

void main() {
    // Box-filtered checker: blend toward the mean where a pixel covers many squares.
    vec2 p = v_xz / u_tile;
    vec2 w = max(fwidth(p), 1e-4);
    vec2 i = 2.0 * (abs(fract((p - 0.5 * w) / 2.0) - 0.5) - abs(fract((p + 0.5 * w) / 2.0) - 0.5)) / w;
    float checker = 0.5 - 0.5 * i.x * i.y;
    vec3 color = mix(LIGHT_TILE, DARK_TILE, checker);

    float shadow = texture(u_shadow_mask, gl_FragCoord.xy / u_viewport).r;
    color *= 1.0 - u_shadow_strength * shadow;

    float r = length(v_xz - u_floor_center) / u_floor_extent;
    f_color = vec4(mix(color, u_background, smoothstep(0.25, 0.95, r)), 1.0);
}
