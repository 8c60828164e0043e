// The lighting of lit.frag.glsl, shared with skin.vert.glsl, which lights the coarser levels of
// detail per vertex (PER_VERTEX): a sky/ground hemisphere ambient and up to MAX_LIGHTS
// directional lights, the first (the key) also giving the Blinn-Phong highlight.

uniform int u_num_lights;                   // 0..MAX_LIGHTS
uniform vec3 u_light_dirs[MAX_LIGHTS];      // direction each light travels (unit)
uniform vec3 u_light_colors[MAX_LIGHTS];
uniform vec3 u_eye;

const vec3 SKY = vec3(0.55, 0.6, 0.7);
const vec3 GROUND = vec3(0.25, 0.22, 0.2);

// `light` multiplies the base colour, `highlight` the specular colour.
void lighting(vec3 normal, vec3 world, vec4 diffuse, vec4 specular,
              out vec3 light, out vec3 highlight) {
    vec3 n = normalize(normal);
    vec3 v = normalize(u_eye - world);
    // Light both sides: VRML models often have open or inconsistently wound geometry.
    if (dot(n, v) < 0.0) n = -n;

    light = mix(GROUND, SKY, 0.5 + 0.5 * n.y) * (0.3 + diffuse.a);   // ambient
    highlight = vec3(0.0);
    for (int i = 0; i < MAX_LIGHTS; ++i) {
        if (i >= u_num_lights) break;
        vec3 l = -u_light_dirs[i];
        float lambert = max(dot(n, l), 0.0);
        light += lambert * u_light_colors[i];
        if (i == 0 && lambert > 0.0) {
            float shine = exp2(1.0 + 9.0 * specular.a);   // VRML shininess 0..1 -> 2..1024
            highlight = pow(max(dot(n, normalize(l + v)), 0.0), shine) * u_light_colors[0];
        }
    }
}
