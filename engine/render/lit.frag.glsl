// Per-segment materials lit by up to MAX_LIGHTS directional lights (the first, the key,
// also gives the Blinn-Phong highlight) and a sky/ground hemisphere ambient (light.glsl), per
// pixel, or per vertex for the coarser levels of detail (PER_VERTEX). A textured
// material multiplies its diffuse colour by the base-colour texture (sRGB, so GL hands it
// over in linear light); a glTF material (linear colours) is lit in linear light and its
// result encoded as sRGB. VRML materials are drawn as they always were.

// The material, from the RGBA32F material texture by the vertex shader: texel (k, material)
// k=0 (diffuse, ambient intensity), k=1 (specular, shininess 0..1), k=2 (emissive, alpha),
// k=3 (textured 0/1, linear 0/1, alpha mode 0 opaque / 1 mask / 2 blend, alpha cutoff)
flat in vec4 v_diffuse;
flat in vec4 v_specular;
flat in vec4 v_emissive;
flat in vec4 v_kind;
uniform sampler2D u_texture;                // this draw's base-colour texture (sRGB8_ALPHA8)
in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
#if PER_VERTEX
in vec3 v_light;       // lighting() at the vertices, interpolated (coarser levels of detail)
in vec3 v_highlight;
#endif

out vec4 f_color;

vec3 srgb_encode(vec3 linear) {
    vec3 c = clamp(linear, 0.0, 1.0);
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(0.0031308, c));
}

void main() {
    vec4 diffuse = v_diffuse;
    vec4 specular = v_specular;
    vec4 emissive = v_emissive;
    vec4 kind = v_kind;
    vec3 base = diffuse.rgb;
    float alpha = emissive.a;
    if (kind.x > 0.5) {
        vec4 texel = texture(u_texture, v_uv);
        base *= texel.rgb;
        if (kind.z > 0.5) alpha *= texel.a;   // glTF ignores texture alpha when OPAQUE
    }
    if (kind.z > 0.5 && kind.z < 1.5 && alpha < kind.w) discard;   // MASK
    if (kind.z > 0.5 && kind.z < 1.5) alpha = 1.0;

#if PER_VERTEX
    vec3 light = v_light;
    vec3 highlight = v_highlight;
#else
    vec3 light, highlight;
    lighting(v_normal, v_world, diffuse, specular, light, highlight);
#endif

    vec3 color = base * light + specular.rgb * highlight + emissive.rgb;
    if (kind.y > 0.5) color = srgb_encode(color);
    f_color = vec4(color, alpha);   // alpha = 1 - transparency (x texture alpha: BLEND)
}
