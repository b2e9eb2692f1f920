// Shared vertex stage for passes that draw the scene from a camera.
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv0;
layout(location = 3) in vec2 a_uv1;

uniform mat4 u_view_proj;

out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv0;
out vec2 v_uv1;
// The depth pre-pass and the shading pass run this with different fragment
// shaders; both must produce the very same depth for their LEQUAL test.
invariant gl_Position;

void main() {
    v_world = a_position;   // meshes are stored in world space
    v_normal = a_normal;
    v_uv0 = a_uv0;
    v_uv1 = a_uv1;
    gl_Position = u_view_proj * vec4(a_position, 1.0);
}
