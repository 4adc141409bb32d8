// Raster baker, geometry stage: the triangle's geometric normal from its counter-clockwise
// winding, cross(p1 - p0, p2 - p0), as the ray tracer computes it (bake/shading.h).
layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;

in vec3 vPosition[];
in vec3 vNormal[];
in vec2 vUv[];

out vec3 gPosition;
out vec3 gNormal;
out vec2 gUv;
flat out vec3 gGeometric;

void main() {
    vec3 g = cross(vPosition[1] - vPosition[0], vPosition[2] - vPosition[0]);
    float l = length(g);
    vec3 n = l > 0.0 ? g / l : vec3(0.0, 0.0, 1.0);
    for (int i = 0; i < 3; ++i) {
        gl_Position = gl_in[i].gl_Position;
        gPosition = vPosition[i];
        gNormal = vNormal[i];
        gUv = vUv[i];
        gGeometric = n;
        EmitVertex();
    }
    EndPrimitive();
}
