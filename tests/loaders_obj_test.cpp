// clshade — OBJ/MTL loader tests: what each statement means, and every kind of bad input.
#include <cmath>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "loaders/obj_loader.h"
#include "loaders/triangulate.h"
#include "loaders_test_util.h"

namespace clshade {
namespace {

using ::testing::HasSubstr;
using testing_loaders::input_error_of;
using testing_loaders::ScratchDir;

const glm::dmat4 kIdentity(1.0);

Scene load(const std::string& path, const glm::dmat4& m = kIdentity) {
    Scene s;
    load_obj_into(s, path, m);
    return s;
}

const Material& material_of(const Scene& s, size_t tri) {
    return s.materials.at(s.triangles.at(tri).material);
}

glm::dvec3 corner(const Scene& s, size_t tri, int c) {
    return glm::dvec3(s.positions.at(s.triangles.at(tri).vertex[c]));
}

// ---- polygon coverage ------------------------------------------------------------------------

double signed_area_xy(const std::vector<glm::dvec2>& p) {
    double a = 0.0;
    for (size_t i = 0; i < p.size(); ++i)
        a += p[i].x * p[(i + 1) % p.size()].y - p[(i + 1) % p.size()].x * p[i].y;
    return 0.5 * a;
}

bool inside_polygon(const std::vector<glm::dvec2>& poly, glm::dvec2 q) {  // even-odd rule
    bool in = false;
    for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
        if ((poly[i].y > q.y) != (poly[j].y > q.y) &&
            q.x < (poly[j].x - poly[i].x) * (q.y - poly[i].y) / (poly[j].y - poly[i].y) + poly[i].x)
            in = !in;
    }
    return in;
}

bool inside_triangle(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c, glm::dvec2 q) {
    auto cr = [](glm::dvec2 o, glm::dvec2 u, glm::dvec2 v) {
        return (u.x - o.x) * (v.y - o.y) - (u.y - o.y) * (v.x - o.x);
    };
    const double d1 = cr(a, b, q), d2 = cr(b, c, q), d3 = cr(c, a, q);
    return (d1 > 0 && d2 > 0 && d3 > 0) || (d1 < 0 && d2 < 0 && d3 < 0);
}

// The triangles cover the polygon exactly: every sample point strictly inside the polygon lies in
// exactly one triangle, every point outside in none, all triangles keep the polygon's winding,
// and their areas add up to the polygon's.
void expect_exact_cover(const std::vector<glm::dvec2>& poly,
                        const std::vector<std::array<glm::dvec2, 3>>& tris) {
    const double area = signed_area_xy(poly);
    double sum = 0.0;
    for (const auto& t : tris) {
        const double a = signed_area_xy({t[0], t[1], t[2]});
        EXPECT_GT(a * area, 0.0) << "a triangle is wound against the polygon (or has no area)";
        sum += a;
    }
    EXPECT_NEAR(sum, area, 1e-5 * std::abs(area));  // the loader stores float positions
    glm::dvec2 lo(1e300), hi(-1e300);
    for (auto p : poly) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    const int n = 97;  // odd, irrational-ish offsets: samples avoid edges and vertices
    int checked = 0;
    for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
            const glm::dvec2 q(lo.x + (hi.x - lo.x) * (i + 0.3183) / n,
                               lo.y + (hi.y - lo.y) * (j + 0.2718) / n);
            int hits = 0;
            for (const auto& t : tris) hits += inside_triangle(t[0], t[1], t[2], q);
            if (inside_polygon(poly, q)) {
                EXPECT_EQ(hits, 1) << "sample (" << q.x << ", " << q.y << ") inside the polygon";
                ++checked;
            } else {
                EXPECT_EQ(hits, 0)
                    << "sample (" << q.x << ", " << q.y << ") outside the polygon is covered";
            }
        }
    }
    EXPECT_GT(checked, 100);
}

std::string obj_polygon_xy(const std::vector<glm::dvec2>& poly) {
    std::string s;
    for (auto p : poly) s += "v " + std::to_string(p.x) + " " + std::to_string(p.y) + " 0\n";
    s += "f";
    for (size_t i = 0; i < poly.size(); ++i) s += " " + std::to_string(i + 1);
    return s + "\n";
}

void expect_obj_covers(const ScratchDir& dir, const std::vector<glm::dvec2>& poly) {
    const Scene s = load(dir.write("poly.obj", obj_polygon_xy(poly)));
    std::vector<std::array<glm::dvec2, 3>> tris;
    for (size_t t = 0; t < s.triangles.size(); ++t)
        tris.push_back({glm::dvec2(corner(s, t, 0)), glm::dvec2(corner(s, t, 1)),
                        glm::dvec2(corner(s, t, 2))});
    EXPECT_EQ(tris.size(), poly.size() - 2);
    expect_exact_cover(poly, tris);
}

TEST(ObjTriangulation, QuadBecomesTwoTrianglesCoveringIt) {
    ScratchDir dir;
    expect_obj_covers(dir, {{0, 0}, {2, 0}, {2, 1}, {0, 1}});
}

// tinyobjloader 2.0.0rc10 splits this dart along its shorter diagonal B-D, which lies outside.
TEST(ObjTriangulation, ConcaveDartQuadStaysInside) {
    ScratchDir dir;
    expect_obj_covers(dir, {{0, 0}, {10, -1}, {9, 0}, {10, 1}});
}

TEST(ObjTriangulation, ConcaveLShapeAndStarAreCoveredExactly) {
    ScratchDir dir;
    expect_obj_covers(dir, {{0, 0}, {3, 0}, {3, 1}, {1, 1}, {1, 3}, {0, 3}});
    std::vector<glm::dvec2> star;
    for (int k = 0; k < 10; ++k) {
        const double a = k * 3.14159265358979 / 5.0, r = (k % 2) ? 0.4 : 1.0;
        star.push_back({r * std::cos(a), r * std::sin(a)});
    }
    expect_obj_covers(dir, star);
    // Clockwise winding (reversed L).
    expect_obj_covers(dir, {{0, 3}, {1, 3}, {1, 1}, {3, 1}, {3, 0}, {0, 0}});
}

TEST(ObjTriangulation, ConcavePolygonInATiltedPlaneProjectsOntoItsDominantPlane) {
    // An L in the plane spanned by (1, 0, 1)/sqrt2 and (0, 1, 0): dominant axis X or Z, not Y.
    const std::vector<glm::dvec2> l = {{0, 0}, {3, 0}, {3, 1}, {1, 1}, {1, 3}, {0, 3}};
    const glm::dvec3 u = glm::normalize(glm::dvec3(1, 0, 0.8)), w(0, 1, 0);
    std::vector<glm::dvec3> poly;
    for (auto p : l) poly.push_back(p.x * u + p.y * w + glm::dvec3(5, 2, 1));
    const auto tris = triangulate_polygon(poly);
    std::vector<std::array<glm::dvec2, 3>> flat;
    for (const auto& t : tris) flat.push_back({l[t[0]], l[t[1]], l[t[2]]});
    expect_exact_cover(l, flat);
}

TEST(ObjTriangulation, CollinearVerticesAddNoDegenerateTriangles) {
    const std::vector<glm::dvec3> square = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0},
                                            {2, 2, 0}, {1, 2, 0}, {0, 2, 0}};
    const auto tris = triangulate_polygon(square);
    for (const auto& t : tris) {
        const glm::dvec3 n = glm::cross(square[t[1]] - square[t[0]], square[t[2]] - square[t[0]]);
        EXPECT_GT(glm::length(n), 1e-9);
    }
    double area = 0.0;
    for (const auto& t : tris)
        area += 0.5 * glm::cross(square[t[1]] - square[t[0]], square[t[2]] - square[t[0]]).z;
    EXPECT_NEAR(area, 4.0, 1e-12);
}

TEST(ObjTriangulation, DegenerateAndSelfIntersectingPolygonsTerminate) {
    EXPECT_EQ(triangulate_polygon({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}}).size(),
              2u);  // all collinear: fan
    const auto bowtie =
        triangulate_polygon({{0, 0, 0}, {1, 1, 0}, {1, 0, 0}, {0, 1, 0}, {0.5, 2, 0}});
    EXPECT_FALSE(bowtie.empty());
    EXPECT_LE(bowtie.size(), 3u);
}

// ---- OBJ statements --------------------------------------------------------------------------

TEST(ObjLoader, GroupsAndUsemtlPerFace) {
    ScratchDir dir;
    dir.write("m.mtl", "newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n");
    const std::string obj = dir.write("g.obj",
                                      "mtllib m.mtl\n"
                                      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
                                      "o thing\ng first\n"
                                      "f 1 2 3\n"  // no usemtl yet: default
                                      "usemtl red\nf 2 4 3\n"
                                      "g second part\n"
                                      "usemtl blue\nf 1 2 4\n"
                                      "usemtl red\nf 1 4 3\n");
    Scene s;
    EXPECT_EQ(load_obj_into(s, obj, kIdentity), 4u);
    ASSERT_EQ(s.triangles.size(), 4u);
    EXPECT_EQ(s.triangles[0].material, 0u);
    EXPECT_EQ(s.materials[0].name, "(default)");
    EXPECT_EQ(s.materials[0].Kd, glm::vec3(0.8f));
    EXPECT_EQ(material_of(s, 1).name, "red");
    EXPECT_EQ(material_of(s, 2).name, "blue");
    EXPECT_EQ(material_of(s, 3).name, "red");
    EXPECT_EQ(s.triangles[1].material, s.triangles[3].material);
    EXPECT_EQ(s.materials.size(), 3u);
    EXPECT_EQ(s.mesh_count, 1);
    EXPECT_TRUE(s.warnings.empty()) << s.warnings[0];
}

TEST(ObjLoader, SeveralMtlFilesOnOneMtllibLine) {
    ScratchDir dir;
    dir.write("a.mtl", "newmtl red\nKd 1 0 0\n");
    dir.write("mats/b.mtl", "newmtl blue\nKd 0 0 1\n");
    const Scene s = load(dir.write("m.obj",
                                   "mtllib a.mtl mats/b.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                                   "usemtl blue\nf 1 2 3\nusemtl red\nf 1 3 2\n"));
    EXPECT_EQ(material_of(s, 0).Kd, glm::vec3(0, 0, 1));
    EXPECT_EQ(material_of(s, 1).Kd, glm::vec3(1, 0, 0));
    EXPECT_TRUE(s.warnings.empty());
}

TEST(ObjLoader, MaterialNamesWithSpaces) {
    ScratchDir dir;
    dir.write("m.mtl", "newmtl my red paint\nKd 1 0 0\nnewmtl my\nKd 0 1 0\n");
    const Scene s = load(dir.write("m.obj",
                                   "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                                   "usemtl my red paint  \nf 1 2 3\nusemtl my\nf 1 3 2\n"));
    EXPECT_EQ(material_of(s, 0).name, "my red paint");
    EXPECT_EQ(material_of(s, 0).Kd, glm::vec3(1, 0, 0));
    EXPECT_EQ(material_of(s, 1).Kd, glm::vec3(0, 1, 0));
}

TEST(ObjLoader, NegativeIndicesAreRelativeToWhatIsDefinedSoFar) {
    ScratchDir dir;
    const Scene s = load(dir.write("n.obj",
                                   "v 9 9 9\n"
                                   "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\n"
                                   "f -3//-1 -2//-1 -1//-1\n"
                                   "v 5 5 5\n"
                                   "f -2 -3 -4\n"));
    ASSERT_EQ(s.triangles.size(), 2u);
    EXPECT_EQ(corner(s, 0, 0), glm::dvec3(0, 0, 0));
    EXPECT_EQ(corner(s, 0, 1), glm::dvec3(1, 0, 0));
    EXPECT_EQ(corner(s, 0, 2), glm::dvec3(0, 1, 0));
    ASSERT_NE(s.triangles[0].normal[0], Triangle::kNoNormal);
    EXPECT_EQ(s.normals[s.triangles[0].normal[2]], glm::vec3(0, 0, 1));
    EXPECT_EQ(corner(s, 1, 0), glm::dvec3(0, 1, 0));  // -2 after the fifth vertex is the fourth
    EXPECT_EQ(corner(s, 1, 2), glm::dvec3(0, 0, 0));
}

TEST(ObjLoader, FacesWithoutVnAreFlatAndFacesWithVnAreSmooth) {
    ScratchDir dir;
    const Scene s = load(dir.write("f.obj",
                                   "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 2\nvn 0 1 1\n"
                                   "f 1 2 3\nf 1/1 2/1 3/1\nf 1/1/1 2/1/2 3//1\nf 1//1 2 3//1\n"));
    ASSERT_EQ(s.triangles.size(), 4u);
    EXPECT_EQ(s.triangles[0].normal[0], Triangle::kNoNormal);
    EXPECT_EQ(s.triangles[1].normal[0], Triangle::kNoNormal);
    ASSERT_NE(s.triangles[2].normal[0], Triangle::kNoNormal);
    EXPECT_EQ(s.normals[s.triangles[2].normal[0]], glm::vec3(0, 0, 1));  // normalised
    EXPECT_NEAR(glm::length(s.normals[s.triangles[2].normal[1]]), 1.0f, 1e-6f);
    EXPECT_EQ(s.triangles[3].normal[0], Triangle::kNoNormal);  // a corner without vn: flat
}

TEST(ObjLoader, CrlfLineEndingsAndNoFinalNewline) {
    ScratchDir dir;
    dir.write("m.mtl", "newmtl shiny\r\nKd 0.1 0.2 0.3\r\nNs 50");
    const Scene s = load(dir.write("c.obj",
                                   "mtllib m.mtl\r\nv 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nv 1 1 0\r\n"
                                   "usemtl shiny\r\nf 1 2 3\r\nf 2 4 3"));
    ASSERT_EQ(s.triangles.size(), 2u);
    EXPECT_EQ(material_of(s, 1).name, "shiny");
    EXPECT_EQ(material_of(s, 1).Kd, glm::vec3(0.1f, 0.2f, 0.3f));
    EXPECT_EQ(material_of(s, 1).Ns, 50.0f);
    EXPECT_TRUE(s.warnings.empty());
}

TEST(ObjLoader, ByteOrderMarkAndTrailingCommentsAreAccepted) {
    ScratchDir dir;
    dir.write("m.mtl",
              "\xEF\xBB\xBFnewmtl grey\nKd 0.5 0.5 0.5 # mid grey\nillum 1 # no specular\n");
    const Scene s = load(dir.write(
        "b.obj", "\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 0 1 0\nmtllib m.mtl\nusemtl grey\nf 1 2 3\n"));
    ASSERT_EQ(s.triangles.size(), 1u);
    EXPECT_EQ(material_of(s, 0).Kd, glm::vec3(0.5f));
    EXPECT_EQ(material_of(s, 0).illum, 1);
    EXPECT_TRUE(s.warnings.empty()) << s.warnings[0];
}

TEST(ObjLoader, MissingMtlGivesExactlyOneWarningAndTheDefaultMaterial) {
    ScratchDir dir;
    const std::string obj = dir.write("m.obj",
                                      "mtllib nowhere.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                                      "usemtl red\nf 1 2 3\nusemtl blue\nf 1 3 2\n");
    const Scene s = load(obj);
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_THAT(s.warnings[0], HasSubstr("nowhere.mtl"));
    EXPECT_THAT(s.warnings[0], HasSubstr("line 1"));
    EXPECT_EQ(s.triangles[0].material, 0u);
    EXPECT_EQ(s.triangles[1].material, 0u);
    EXPECT_EQ(s.materials.size(), 1u);
}

TEST(ObjLoader, UnknownUsemtlNameWarnsOnceAndUsesTheDefault) {
    ScratchDir dir;
    dir.write("m.mtl", "newmtl red\nKd 1 0 0\n");
    const Scene s = load(dir.write("m.obj",
                                   "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                                   "usemtl rde\nf 1 2 3\nusemtl rde\nf 1 3 2\n"));
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_THAT(s.warnings[0], HasSubstr("'rde'"));
    EXPECT_EQ(s.triangles[0].material, 0u);
}

TEST(ObjLoader, MtlFieldsAndTexturePathsResolvedAgainstTheMtlFolder) {
    ScratchDir dir;
    dir.write(
        "mats/lib.mtl",
        "# a comment\n"
        "newmtl full\n"
        "Ka 0.1 0.2 0.3\nKd 0.4 0.5 0.6\nKs 0.7 0.8 0.9\nKe 1 2 3\nNs 64\nillum 1\nd 0.25\n"
        "map_Kd tex/diffuse.png\nmap_Ks -s 2 2 1 spec.png\nmap_Ns ns.png\nmap_d ../alpha.png\n"
        "bump -bm 0.5 bump.png\n"
        "newmtl tr\nTr 0.25\nKd 0.5\nmap_bump nrm.png\n"
        "newmtl both\nd 0.9\nTr 0.5\n"
        "newmtl bare\n"
        "newmtl odd\nillum 7\n"
        "newmtl odd2\nillum 5\n");
    const Scene s =
        load(dir.write("m.obj", "mtllib mats/lib.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
    ASSERT_EQ(s.materials.size(), 7u);
    const Material& m = s.materials[1];
    EXPECT_EQ(m.name, "full");
    EXPECT_EQ(m.Ka, glm::vec3(0.1f, 0.2f, 0.3f));
    EXPECT_EQ(m.Kd, glm::vec3(0.4f, 0.5f, 0.6f));
    EXPECT_EQ(m.Ks, glm::vec3(0.7f, 0.8f, 0.9f));
    EXPECT_EQ(m.Ke, glm::vec3(1, 2, 3));
    EXPECT_EQ(m.Ns, 64.0f);
    EXPECT_EQ(m.illum, 1);
    EXPECT_EQ(m.d, 0.25f);
    const std::filesystem::path mats = std::filesystem::path(dir.path("mats"));
    EXPECT_EQ(m.map_Kd.path, (mats / "tex/diffuse.png").string());
    EXPECT_EQ(m.map_Ks.path, (mats / "spec.png").string());
    EXPECT_EQ(m.map_Ns.path, (mats / "ns.png").string());
    EXPECT_EQ(m.map_d.path, dir.path("alpha.png"));
    EXPECT_EQ(m.map_bump.path, (mats / "bump.png").string());

    EXPECT_EQ(s.materials[2].d, 0.75f);             // Tr = 1 - d
    EXPECT_EQ(s.materials[2].Kd, glm::vec3(0.5f));  // one number is grey
    EXPECT_EQ(s.materials[2].map_bump.path, (mats / "nrm.png").string());
    EXPECT_EQ(s.materials[3].d, 0.9f);  // d wins over Tr
    // Omitted fields keep the SPEC 3.1 defaults.
    const Material& bare = s.materials[4];
    EXPECT_EQ(bare.Ka, glm::vec3(0.0f));
    EXPECT_EQ(bare.Kd, glm::vec3(0.8f));
    EXPECT_EQ(bare.Ks, glm::vec3(0.0f));
    EXPECT_EQ(bare.Ns, 1.0f);
    EXPECT_EQ(bare.illum, 2);
    EXPECT_TRUE(bare.map_Kd.path.empty());
    // illum 7 and 5 are kept, with one warning per material.
    EXPECT_EQ(s.materials[5].illum, 7);
    EXPECT_EQ(s.materials[6].illum, 5);
    ASSERT_EQ(s.warnings.size(), 2u);
    EXPECT_THAT(s.warnings[0], HasSubstr("'odd'"));
    EXPECT_THAT(s.warnings[0], HasSubstr("illum 7"));
    EXPECT_THAT(s.warnings[1], HasSubstr("'odd2'"));
}

TEST(ObjLoader, TransformMovesPositionsAndNormalsUseTheInverseTranspose) {
    ScratchDir dir;
    // A plane x + y = 1 with its normal (1, 1, 0)/sqrt2 as vn.
    const std::string obj =
        dir.write("t.obj", "v 1 0 0\nv 0 1 0\nv 1 0 1\nvn 1 1 0\nf 1//1 2//1 3//1\n");
    const glm::dmat4 m =
        glm::scale(glm::translate(glm::dmat4(1.0), glm::dvec3(10, 20, 30)), glm::dvec3(2, 1, 1));
    const Scene s = load(obj, m);
    EXPECT_EQ(corner(s, 0, 0), glm::dvec3(12, 20, 30));
    EXPECT_EQ(corner(s, 0, 1), glm::dvec3(10, 21, 30));
    EXPECT_EQ(corner(s, 0, 2), glm::dvec3(12, 20, 31));
    // The scaled plane is x/2 + y = const: its normal is (0.5, 1, 0) normalised, not (2, 1, 0).
    const glm::vec3 n = s.normals[s.triangles[0].normal[0]];
    const glm::vec3 expected = glm::normalize(glm::vec3(0.5f, 1.0f, 0.0f));
    EXPECT_NEAR(n.x, expected.x, 1e-6f);
    EXPECT_NEAR(n.y, expected.y, 1e-6f);
    EXPECT_NEAR(n.z, 0.0f, 1e-6f);
    // The normal stays perpendicular to the transformed surface.
    const glm::dvec3 edge = corner(s, 0, 1) - corner(s, 0, 0);
    EXPECT_NEAR(glm::dot(glm::dvec3(n), edge), 0.0, 1e-6);
    EXPECT_FALSE(s.bounds.empty);
    EXPECT_EQ(s.bounds.min, glm::vec3(10, 20, 30));
    EXPECT_EQ(s.bounds.max, glm::vec3(12, 21, 31));
}

TEST(ObjLoader, MirroringTransformKeepsWindingConsistentWithNormals) {
    ScratchDir dir;
    const std::string obj =
        dir.write("t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n");
    const Scene s = load(obj, glm::scale(glm::dmat4(1.0), glm::dvec3(1, 1, -1)));
    const glm::dvec3 geometric =
        glm::cross(corner(s, 0, 1) - corner(s, 0, 0), corner(s, 0, 2) - corner(s, 0, 0));
    const glm::vec3 n = s.normals[s.triangles[0].normal[0]];
    EXPECT_EQ(n, glm::vec3(0, 0, -1));
    EXPECT_GT(glm::dot(geometric, glm::dvec3(n)), 0.0);
}

TEST(ObjLoader, AppendsToAnExistingSceneAndKeepsMaterialZero) {
    ScratchDir dir;
    dir.write("m.mtl", "newmtl red\nKd 1 0 0\n");
    const std::string obj =
        dir.write("m.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n");
    Scene s;
    load_obj_into(s, obj, kIdentity);
    load_obj_into(s, obj, glm::translate(glm::dmat4(1.0), glm::dvec3(0, 0, 5)));
    EXPECT_EQ(s.mesh_count, 2);
    ASSERT_EQ(s.triangles.size(), 2u);
    EXPECT_EQ(s.materials[0].name, "(default)");
    EXPECT_EQ(material_of(s, 1).name, "red");
    EXPECT_EQ(corner(s, 1, 0), glm::dvec3(0, 0, 5));
    EXPECT_EQ(s.bounds.max.z, 5.0f);
}

TEST(ObjLoader, CommentsForwardReferencesAndIgnoredStatements) {
    ScratchDir dir;
    const Scene s =
        load(dir.write("m.obj",
                       "# header\n  \n\tv 0 0 0 # trailing\ns 1\nf 1 2 3\nv 1 0 0\nv 0 1 0\n"
                       "l 1 2\nl 2 3\nvp 0.5\nv 0 0 1 1.0 0.5 0.25\n"));
    EXPECT_EQ(s.triangles.size(), 1u);
    ASSERT_EQ(s.warnings.size(), 2u);  // once for `l`, once for `vp`
    EXPECT_THAT(s.warnings[0], HasSubstr("'l'"));
    EXPECT_THAT(s.warnings[1], HasSubstr("'vp'"));
    // Only the vertices that faces use count toward the bounds.
    EXPECT_EQ(s.bounds.max, glm::vec3(1, 1, 0));
}

// ---- bad input -------------------------------------------------------------------------------

void expect_obj_error(const std::string& content, const std::string& place,
                      const std::string& what) {
    ScratchDir dir;
    const std::string path = dir.write("bad.obj", content);
    const std::string msg = input_error_of([&] { load(path); });
    EXPECT_THAT(msg, HasSubstr("bad.obj")) << content;
    EXPECT_THAT(msg, HasSubstr(place)) << content;
    EXPECT_THAT(msg, HasSubstr(what)) << content;
}

const char* kTri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

TEST(ObjErrors, FaceIndexOutOfRangeNamesTheLine) {
    expect_obj_error(std::string(kTri) + "f 1 2 3\nf 1 2 4\n", "line 5", "out of range");
    expect_obj_error(std::string(kTri) + "f 1 2 -4\n", "line 4", "out of range");
    expect_obj_error(std::string(kTri) + "vn 0 0 1\nf 1//1 2//2 3//1\n", "line 5",
                     "normal index 2");
    expect_obj_error(std::string(kTri) + "f 1/1 2/1 3/1\n", "line 4", "texture index");
}

TEST(ObjErrors, ZeroIndexNamesTheLine) {
    expect_obj_error(std::string(kTri) + "f 0 1 2\n", "line 4", "index 0");
}

TEST(ObjErrors, HugeAndMalformedIndices) {
    expect_obj_error(std::string(kTri) + "f 99999999999 1 2\n", "line 4", "out of range");
    expect_obj_error(std::string(kTri) + "f 99999999999999999999999 1 2\n", "line 4",
                     "not an integer");
    expect_obj_error(std::string(kTri) + "f -9223372036854775808 1 2\n", "line 4", "out of range");
    expect_obj_error(std::string(kTri) + "f 1 2 x\n", "line 4", "not an integer");
    expect_obj_error(std::string(kTri) + "f 1 2 3/\n", "line 4", "");
    expect_obj_error(std::string(kTri) + "f 1/1/1/1 2 3\n", "line 4", "more than 3 parts");
    expect_obj_error(std::string(kTri) + "f 1 2 3//\n", "line 4", "empty normal index");
}

TEST(ObjErrors, FacesWithTooFewVertices) {
    expect_obj_error(std::string(kTri) + "f\n", "line 4", "at least 3 vertices");
    expect_obj_error(std::string(kTri) + "f 1 2\n", "line 4", "at least 3 vertices");
    expect_obj_error(std::string(kTri) + "f 1 2 # 3\n", "line 4", "at least 3 vertices");
}

TEST(ObjErrors, NanOrInfiniteNumbers) {
    expect_obj_error("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", "line 2", "not finite");
    expect_obj_error("v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n", "line 3", "not finite");
    expect_obj_error("v 0 0 0\nv 1 0 0\nv 0 1e999 0\nf 1 2 3\n", "line 3", "not finite");
    expect_obj_error(std::string(kTri) + "vn 0 NaN 1\nf 1//1 2//1 3//1\n", "line 4", "not finite");
    expect_obj_error("v 0 0 0\nv 1 0 0\nv 0 1,5 0\nf 1 2 3\n", "line 3", "not a number");
    expect_obj_error("v 0 0\n", "line 1", "expected 3 to 7 numbers");
    expect_obj_error(std::string(kTri) + "vn 0 1\n", "line 4", "expected 3 numbers");
}

TEST(ObjErrors, BinaryContent) {
    std::string garbage = std::string(kTri) + "f 1 2 3\n";
    garbage += std::string(
        "\x7f"
        "ELF\x02\x01\x01\x00\x00",
        9);
    expect_obj_error(garbage, "line 5", "binary");
}

TEST(ObjErrors, NoTriangles) {
    expect_obj_error("# only a comment\n", "bad.obj", "no faces");
    expect_obj_error(kTri, "bad.obj", "no faces");
    expect_obj_error("", "bad.obj", "no faces");
}

TEST(ObjErrors, MissingOrUnreadableFile) {
    ScratchDir dir;
    const std::string missing = dir.path("absent.obj");
    EXPECT_THAT(input_error_of([&] { load(missing); }), HasSubstr(missing));
    EXPECT_THAT(input_error_of([&] { load(missing); }), HasSubstr("not found"));
    dir.write("folder.obj/x", "");
    EXPECT_THAT(input_error_of([&] { load(dir.path("folder.obj")); }), HasSubstr("directory"));
}

void expect_mtl_error(const std::string& mtl, const std::string& place, const std::string& what) {
    ScratchDir dir;
    dir.write("bad.mtl", mtl);
    const std::string obj =
        dir.write("ok.obj", std::string("mtllib bad.mtl\n") + kTri + "f 1 2 3\n");
    const std::string msg = input_error_of([&] { load(obj); });
    EXPECT_THAT(msg, HasSubstr("bad.mtl")) << mtl;
    EXPECT_THAT(msg, HasSubstr(place)) << mtl;
    EXPECT_THAT(msg, HasSubstr(what)) << mtl;
}

TEST(MtlErrors, MalformedNumbersNameTheMtlLine) {
    expect_mtl_error("newmtl a\nKa 0 0 0\nKd 0.5 abc 0.2\n", "line 3", "not a number");
    expect_mtl_error("newmtl a\nNs fast\n", "line 2", "not a number");
    expect_mtl_error("newmtl a\nKd 0.5 0.5\n", "line 2", "expected 1 or 3 numbers");
    expect_mtl_error("newmtl a\nillum 2.5\n", "line 2", "illum");
    expect_mtl_error("newmtl a\nd nan\n", "line 2", "not finite");
    expect_mtl_error("newmtl a\nd 1.5\n", "line 2", "outside [0, 1]");
    // "newmtl" with no name is Blender's unnamed material and loads (issue 10): LoaderNames.*
}

TEST(MtlErrors, NegativeColours) {
    expect_mtl_error("newmtl a\n\nKs -1 0 0\n", "line 3", "negative");
    expect_mtl_error("newmtl a\nKe 0 0 -0.1\n", "line 2", "negative");
    expect_mtl_error("newmtl a\nKd -0.5\n", "line 2", "negative");
}

TEST(MtlErrors, BinaryMtl) {
    expect_mtl_error(std::string("newmtl a\n\x01\x02\x03", 12), "line 2", "binary");
}

TEST(ObjErrors, FailedLoadLeavesTheSceneUntouched) {
    ScratchDir dir;
    dir.write("m.mtl", "newmtl red\nKd 1 0 0\n");
    const std::string good = dir.write("good.obj", std::string(kTri) + "f 1 2 3\n");
    const std::string bad =
        dir.write("bad.obj", std::string("mtllib m.mtl\n") + kTri + "l 1 2\nf 1 2 9\n");
    Scene s;
    load_obj_into(s, good, kIdentity);
    input_error_of([&] { load_obj_into(s, bad, kIdentity); });
    EXPECT_EQ(s.triangles.size(), 1u);
    EXPECT_EQ(s.positions.size(), 3u);
    EXPECT_EQ(s.materials.size(), 1u);
    EXPECT_TRUE(s.warnings.empty());
    EXPECT_EQ(s.mesh_count, 1);
}

// Whatever the bytes, the loader returns or throws an InputError: never a crash or a hang.
TEST(ObjErrors, MutatedInputNeverCrashes) {
    ScratchDir dir;
    dir.write("m.mtl", "newmtl red\nKd 1 0 0\nNs 10\n");
    const std::string seed =
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\nvt 0 0\n"
        "g a\nusemtl red\nf 1/1/1 2/1/1 3/1/1\nf -1 -2 -3 1\no b\nf 1 2 4 3\n";
    const char* pieces[] = {"f",    " ",           "/",           "//",  "-",      "0",
                            "1",    "99999999999", "-2147483649", "nan", "\n",     "\r",
                            "v",    "vn",          "#",           "\\",  "usemtl", "mtllib",
                            "\x00", "\xff",        "1e308",       "."};
    std::mt19937 rng(1234);
    int ok = 0, errors = 0;
    for (int iter = 0; iter < 1500; ++iter) {
        std::string text = seed;
        const int edits = 1 + static_cast<int>(rng() % 6);
        for (int e = 0; e < edits; ++e) {
            const size_t at = rng() % (text.size() + 1);
            const std::string piece(pieces[rng() % (sizeof pieces / sizeof *pieces)]);
            const std::string p = piece.empty() ? std::string(1, '\0') : piece;
            if (rng() % 2)
                text.insert(at, p);
            else
                text.replace(at, std::min<size_t>(p.size(), text.size() - at), p);
        }
        const std::string path = dir.write("fuzz.obj", text);
        try {
            Scene s;
            load_obj_into(s, path, kIdentity);
            ++ok;
            for (const Triangle& t : s.triangles) {
                for (int c = 0; c < 3; ++c) {
                    ASSERT_LT(t.vertex[c], s.positions.size());
                    if (t.normal[0] != Triangle::kNoNormal) {
                        ASSERT_LT(t.normal[c], s.normals.size());
                    }
                }
                ASSERT_LT(t.material, s.materials.size());
            }
        } catch (const InputError&) {
            ++errors;
        }
    }
    EXPECT_GT(ok, 0);
    EXPECT_GT(errors, 0);
}

}  // namespace
}  // namespace clshade
