// clshade — inputs the fuzz targets (fuzz/, docs/reliability.md) found to break a reader, each
// reduced to its essence and kept here as a plain test, so the fix stays fixed without a fuzzer.
#include <gtest/gtest.h>

#include "common/errors.h"
#include "loaders/mtl_loader.h"
#include "loaders/obj_loader.h"
#include "loaders_test_util.h"

namespace clshade {
namespace {

using testing_loaders::input_error_of;
using testing_loaders::ScratchDir;

// mtl_fuzzer: `Ks 1e39` is a finite double but an infinite float, and parse_mtl returned a
// material with an infinite Ks (every later shading of it NaN). Now a clean error on its line.
TEST(FuzzRegression, MtlNumberBeyondFloatRangeIsAnError) {
    ScratchDir dir;
    for (const char* statement : {"Ks 1e39 0.9 0.9", "Kd 0.5 3.5e38 0.5", "Ns 1e39", "Ke 1e300"}) {
        const std::string path = dir.write("a.mtl", std::string("newmtl a\n") + statement + "\n");
        const std::string e = input_error_of([&] { parse_mtl(path); });
        EXPECT_NE(e.find(path + ": line 2: "), std::string::npos) << e;
        EXPECT_NE(e.find("beyond the float range"), std::string::npos) << e;
    }
    // The largest float itself is still a (finite) value.
    const std::string path = dir.write("b.mtl", "newmtl b\nKs 3.4e38\n");
    const MtlFile m = parse_mtl(path);
    ASSERT_EQ(m.materials.size(), 1u);
    EXPECT_TRUE(std::isfinite(m.materials[0].Ks.x));
}

}  // namespace
}  // namespace clshade
