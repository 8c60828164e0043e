// Per-segment materials lit by a directional key light, a weaker fill light and a
// sky/ground hemisphere ambient, with Blinn-Phong highlights.

// RGBA32F, texel (k, material): k=0 (diffuse, ambient intensity),
// k=1 (specular, shininess 0..1), k=2 (emissive, alpha)
uniform sampler2D u_materials;
uniform vec3 u_light_dir;   // direction the key light travels (unit)
uniform vec3 u_fill_dir;    // direction the fill light travels (unit)
uniform vec3 u_eye;

in vec3 v_world;
in vec3 v_normal;
flat in uint v_material;

out vec4 f_color;

const vec3 KEY = vec3(0.78, 0.75, 0.7);
const vec3 FILL = vec3(0.22, 0.25, 0.3);
const vec3 SKY = vec3(0.55, 0.6, 0.7);
const vec3 GROUND = vec3(0.25, 0.22, 0.2);

void main() {
    int m = int(v_material);
    vec4 diffuse = texelFetch(u_materials, ivec2(0, m), 0);
    vec4 specular = texelFetch(u_materials, ivec2(1, m), 0);
    vec4 emissive = texelFetch(u_materials, ivec2(2, m), 0);

    vec3 n = normalize(v_normal);
    vec3 v = normalize(u_eye - v_world);
    // Light both sides: VRML models often have open or inconsistently wound geometry.
    if (dot(n, v) < 0.0) n = -n;

    vec3 l = -u_light_dir;
    float key = max(dot(n, l), 0.0);
    float fill = max(dot(n, -u_fill_dir), 0.0);
    vec3 ambient = mix(GROUND, SKY, 0.5 + 0.5 * n.y) * (0.3 + diffuse.a);
    vec3 h = normalize(l + v);
    float shine = exp2(1.0 + 9.0 * specular.a);   // VRML shininess 0..1 -> exponent 2..1024
    float highlight = key > 0.0 ? pow(max(dot(n, h), 0.0), shine) : 0.0;

    vec3 color = diffuse.rgb * (ambient + key * KEY + fill * FILL)
               + specular.rgb * highlight * KEY + emissive.rgb;
    f_color = vec4(color, emissive.a);   // alpha = 1 - transparency
}
