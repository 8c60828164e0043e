// Per-segment materials lit by up to MAX_LIGHTS directional lights (the first, the key,
// also gives the Blinn-Phong highlight) and a sky/ground hemisphere ambient. A textured
// material multiplies its diffuse colour by the base-colour texture (sRGB, so GL hands it
// over in linear light); a glTF material (linear colours) is lit in linear light and its
// result encoded as sRGB. VRML materials are drawn as they always were.

// RGBA32F, texel (k, material): k=0 (diffuse, ambient intensity),
// k=1 (specular, shininess 0..1), k=2 (emissive, alpha),
// k=3 (textured 0/1, linear 0/1, alpha mode 0 opaque / 1 mask / 2 blend, alpha cutoff)
uniform sampler2D u_materials;
uniform sampler2D u_texture;                // this draw's base-colour texture (sRGB8_ALPHA8)
uniform int u_num_lights;                   // 0..MAX_LIGHTS
uniform vec3 u_light_dirs[MAX_LIGHTS];      // direction each light travels (unit)
uniform vec3 u_light_colors[MAX_LIGHTS];
uniform vec3 u_eye;

in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
flat in uint v_material;

out vec4 f_color;

const vec3 SKY = vec3(0.55, 0.6, 0.7);
const vec3 GROUND = vec3(0.25, 0.22, 0.2);

vec3 srgb_encode(vec3 linear) {
    vec3 c = clamp(linear, 0.0, 1.0);
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(0.0031308, c));
}

void main() {
    int m = int(v_material);
    vec4 diffuse = texelFetch(u_materials, ivec2(0, m), 0);
    vec4 specular = texelFetch(u_materials, ivec2(1, m), 0);
    vec4 emissive = texelFetch(u_materials, ivec2(2, m), 0);
    vec4 kind = texelFetch(u_materials, ivec2(3, m), 0);
    vec3 base = diffuse.rgb;
    float alpha = emissive.a;
    if (kind.x > 0.5) {
        vec4 texel = texture(u_texture, v_uv);
        base *= texel.rgb;
        if (kind.z > 0.5) alpha *= texel.a;   // glTF ignores texture alpha when OPAQUE
    }
    if (kind.z > 0.5 && kind.z < 1.5 && alpha < kind.w) discard;   // MASK
    if (kind.z > 0.5 && kind.z < 1.5) alpha = 1.0;

    vec3 n = normalize(v_normal);
    vec3 v = normalize(u_eye - v_world);
    // Light both sides: VRML models often have open or inconsistently wound geometry.
    if (dot(n, v) < 0.0) n = -n;

    vec3 light = mix(GROUND, SKY, 0.5 + 0.5 * n.y) * (0.3 + diffuse.a);   // ambient
    vec3 highlight = vec3(0.0);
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

    vec3 color = base * light + specular.rgb * highlight + emissive.rgb;
    if (kind.y > 0.5) color = srgb_encode(color);
    f_color = vec4(color, alpha);   // alpha = 1 - transparency (x texture alpha: BLEND)
}
