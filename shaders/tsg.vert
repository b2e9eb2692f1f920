// Texture-space G-buffer, vertex stage: place each vertex at its lightmap UV.
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv0;
layout(location = 3) in vec2 a_uv1;

out vec3 g_world;
out vec3 g_normal;
out vec2 g_uv0;
out vec2 g_uv1;

void main() {
    g_world = a_position;
    g_normal = a_normal;
    g_uv0 = a_uv0;
    g_uv1 = a_uv1;
    gl_Position = vec4(a_uv1 * 2.0 - 1.0, 0.0, 1.0);
}
