// Glyph coverage (the atlas's one channel) times the vertex colour's alpha.
uniform sampler2D u_atlas;

in vec2 v_uv;
in vec4 v_color;

out vec4 f_color;

void main() {
    f_color = vec4(v_color.rgb, v_color.a * texture(u_atlas, v_uv).r);
}
