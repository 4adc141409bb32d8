// The skybox: a unit cube around the eye (36 vertices from gl_VertexID, no attributes),
// drawn with the view's rotation only, so that the environment is at infinity.
uniform mat4 uViewProjRot;  // projection x rotation part of the view
out vec3 vDir;

const int kIndex[36] = int[36](0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
                               2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5);

void main() {
    int c = kIndex[gl_VertexID];
    vec3 p = vec3((c & 1) != 0 ? 1.0 : -1.0, (c & 2) != 0 ? 1.0 : -1.0, (c & 4) != 0 ? 1.0 : -1.0);
    vDir = p;
    gl_Position = uViewProjRot * vec4(p, 1.0);
}
