// The kernels' functions (ScanKernels.hpp holds the types). No include guard: the test suite
// declares them a second time in namespace kernels::baseline (tests/sim/ScanKernelsBaseline.hpp).

/// Air rays from `origin` along unit `directions` through the port (PortOptics::trace): per ray
/// six numbers, the water ray's origin and unit direction (as in a WaterRay), with a zero
/// direction where the ray misses the port's side or is totally reflected.
void tracePort(const Port& port, const double origin[3], const double* directions, std::size_t n,
               double* rays);

/// A line's fan (ScannerGeometry::laserFan) in another frame: the air directions
/// weights[2 i] central + weights[2 i + 1] axis from `origin` through the port, then moved by
/// the rigid motion (R row-major, t) and rounded to float, as Embree takes them: three floats
/// each of origin and direction, all zero where the port reflects the ray totally.
void laserFan(const Port& port, const double origin[3], const double central[3],
              const double axis[3], const double* weights, std::size_t n, const double R[9],
              const double t[3], float* origins, float* directions);

/// The refracted paths from water points to `center` behind the port (PortOptics::pathToCenter):
/// per path six numbers, the unit air direction leaving the centre and the point on the outer
/// face (as in a PortPath), and ok[i] = 0 where the point is not in front of the port.
void pathsToCenter(const Port& port, const double center[3], const double* points, std::size_t n,
                   double* paths, std::uint8_t* ok);

/// The refractive projection (ScannerGeometry::project) of n water points through the camera
/// port (camera centre at the origin): per point its pixel (u v), the point where its path
/// crosses the port's outer face (x y z), and ok[i] = 0 where the point is behind the port or
/// off the image.
void project(const Port& port, const Image& image, const double* points, std::size_t n,
             double* pixels, double* outer_points, std::uint8_t* ok);

/// The exact reconstruction (ScannerModel.cpp) of n pixels (u v pairs) of one line: where each
/// pixel's camera ray meets the sheet, searched on the fan tangent from starts[i] by a Newton
/// step (the laser ray's derivative in the tangent is analytic), then secant steps where that
/// is not enough, within 1 nm between the rays.
void reconstructExact(const Port& camera_port, const Port& laser_port, const Image& camera,
                      const Sheet& sheet, const double* pixels, const double* starts, std::size_t n,
                      double* points, std::uint8_t* status);

/// Return strength (docs/scanner-model.md §4.5: albedo, incidence, two-way attenuation exp(-2 c R),
/// spreading 1/R^2) of the n rays of a fan, given per ray its float origin and unit direction
/// and what it hit: the struck surface's normal turned into the fan's frame, its albedo, and
/// the range R (where a ray hit nothing, the intensity and the points are NaN). Also the hit
/// points (x y z) and the same points moved by the rigid motion (R_move row-major, t_move).
void fanReturns(const float* origins, const float* directions, const FanHits& hits,
                const Surfaces& surfaces, double attenuation_per_m, std::size_t n,
                const double R_move[9], const double t_move[3], double* intensity, double* points,
                double* moved_points);

/// The visibility rays of n lit spots (x y z each): from the spot to where its camera path
/// leaves the water (outer_points, moved by the rigid motion R row-major, t into the spots'
/// frame), as the unit direction (x y z) and the length.
void visibilityRays(const double* spots, const double* outer_points, std::size_t n,
                    const double R[9], const double t[3], double* directions, double* lengths);

/// Where the stripe between neighbouring samples k and k + 1 of n (k < n - 1) crosses image row
/// centres, given each sample's pixel (u v) and surface point (x y z): span_ok[k] = 1 where the
/// two are close enough to be one continuous stripe (|dv| within [1e-12, max_row_gap_px], the
/// points within max_point_gap_m), and the rows from row_begin[k] to before row_end[k] (within
/// [0, rows)) whose centres row + 0.5 lie in [min v, max v).
void peakSpans(const double* pixels, const double* points, std::size_t n, int rows,
               double max_row_gap_px, double max_point_gap_m, double* span_ok, double* row_begin,
               double* row_end);

/// e^x for n values, within 2 ulp of the correctly rounded result, by the same elementwise
/// operations on every processor (so the same bits), and vectorised.
void exponential(const double* x, std::size_t n, double* out);

/// The stripe's image width (SensorEffects' stripeSigmaPx, its plain reference) at n spots,
/// given each spot's surface normal (x y z, any length) and its position seen from the camera
/// (x y z: the distance is its length), the line's unit sheet normal, the optics' width
/// (pixels), the sheet's 1/e^2 full thickness (metres) and the image scale at 1 m (pixels):
/// sigma[i], and amplitude[i] = intensity[i] times the optics' width over sigma[i].
void stripeWidths(const double* normals, const double* views, const double* intensity,
                  std::size_t n, const double sheet_normal[3], double stripe_sigma_px,
                  double thickness_m, double px_per_m_at_1m, double* sigma, double* amplitude);

/// Undistorts n normalised image points (x y pairs) through the Brown-Conrady coefficients
/// k (k1 k2 p1 p2): five Newton steps from each point (SensorEffects' undistortNormalized is
/// the plain reference), ok[i] = 0 (else 1) where they did not settle to 1e-12 or the lens
/// folds (a double: flags stored as bytes among the doubles stop the loop's vectors).
void undistort(const double k[4], const double* distorted, std::size_t n, double* points,
               double* ok);
