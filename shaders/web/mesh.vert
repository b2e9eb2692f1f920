// The page's vertex stage for every scene pass (GLSL ES 3.00; the loader adds
// the #version line). Meshes are in world space, as natively (mesh.vert).
in vec3 a_position;
in vec3 a_normal;
in vec2 a_uv0;
in vec2 a_uv1;

uniform mat4 u_view_proj;

out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv0;
out vec2 v_uv1;

void main() {
    v_world = a_position;
    v_normal = a_normal;
    v_uv0 = a_uv0;
    v_uv1 = a_uv1;
    gl_Position = u_view_proj * vec4(a_position, 1.0);
}
