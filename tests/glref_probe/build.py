#!/usr/bin/env python3
"""Build `glref-probe`: glref (../shared/glref/glref.c) with an f32 colour
buffer and a pixel probe, to read Mesa's colours before they are rounded to
8 bits (how issue 12's 1-ulp differences were found).

    python3 tests/glref_probe/build.py [OUT]            # default target/glref-probe
    GLREF_PROBE="X Y [X Y ...]" target/glref-probe -q SCENE MESH -
    GLREF_COSCUT=1 target/glref-probe -q SCENE MESH -    # light 0's spotCosCutoff

X, Y are OpenGL window coordinates (row 0 at the bottom; a PNG row r is
H - 1 - r). Each probe prints `PROBE X Y r(bits) g(bits) b(bits) a(bits)`.
Drawn flat (`-D "shade flat"`), a pixel of a triangle whose last vertex is
V reads V's lit colour in f32: reorder the triangle's indices to read each
vertex. The patch is applied to a copy in the output's folder; glref itself
is unchanged.
"""
import os
import subprocess
import sys

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.dirname(os.path.dirname(here))
src = os.environ.get("LUMEN_SHARED", os.path.join(root, "..", "shared"))
src = os.path.join(src, "glref", "glref.c")
out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "target", "glref-probe")

text = open(src).read()


def patch(old, new):
    global text
    if old not in text:
        sys.exit(f"glref.c changed: cannot find {old[:60]!r}")
    text = text.replace(old, new, 1)


patch(
    "unsigned char *fb = calloc((size_t)sc.w * sc.h, 4);",
    "float *fb = calloc((size_t)sc.w * sc.h, 16);",
)
patch(
    "OSMesaMakeCurrent(ctx, fb, GL_UNSIGNED_BYTE, sc.w, sc.h)",
    "OSMesaMakeCurrent(ctx, fb, GL_FLOAT, sc.w, sc.h)",
)
patch(
    '    check_gl("glReadPixels");\n',
    '''    check_gl("glReadPixels");
    for (const char *pr = getenv("GLREF_PROBE"); pr && *pr;) {
        int px, py, nn = 0;
        if (sscanf(pr, "%d %d%n", &px, &py, &nn) != 2) break;
        pr += nn;
        float c[4];
        unsigned u[4];
        glReadPixels(px, py, 1, 1, GL_RGBA, GL_FLOAT, c);
        memcpy(u, c, sizeof u);
        printf("PROBE %d %d", px, py);
        for (int k = 0; k < 4; k++) printf(" %.9g(%08x)", c[k], u[k]);
        printf("\\n");
    }
''',
)
patch(
    "    if (sc.shade == SHADE_PHONG) prog = build_phong(&sc);",
    '''    if (getenv("GLREF_COSCUT")) {
        static const char *vs = "#version 120\\nvoid main(){ gl_Position = gl_Vertex; }\\n";
        static const char *fs = "#version 120\\nvoid main(){ gl_FragColor = vec4(gl_LightSource[0].spotCosCutoff); }\\n";
        GLuint pr = glCreateProgram();
        glAttachShader(pr, compile(GL_VERTEX_SHADER, vs));
        glAttachShader(pr, compile(GL_FRAGMENT_SHADER, fs));
        glLinkProgram(pr);
        glUseProgram(pr);
        glDisable(GL_DEPTH_TEST);
        glDisable(GL_CULL_FACE);
        glBegin(GL_TRIANGLES); glVertex2f(-1, -1); glVertex2f(3, -1); glVertex2f(-1, 3); glEnd();
        float c[4];
        unsigned u;
        glReadPixels(0, 0, 1, 1, GL_RGBA, GL_FLOAT, c);
        memcpy(&u, c, sizeof u);
        printf("COSCUT %.9g %08x\\n", c[0], u);
        return 0;
    }
    if (sc.shade == SHADE_PHONG) prog = build_phong(&sc);''',
)
os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
c_file = out + ".c"
open(c_file, "w").write(text)
flags = subprocess.run(
    ["pkg-config", "--cflags", "--libs", "osmesa", "libpng"],
    check=True, capture_output=True, text=True,
).stdout.split()
subprocess.run(["gcc", "-O2", "-std=gnu11", "-o", out, c_file, *flags, "-lm"], check=True)
print(f"built {out}")
