/* W = J_c M^-1 J_c^T of finger R's material contact point, in the knock's contact frame
 * (catchplan.finger.knock_mobility): W = (W_tt, W_tn, W_nn) [1/kg]. M by Cholesky. */
static inline void catchplan__mobility(double q1, double theta, double W[3]) {
    double m[12];
    catchplan__chain(q1, m);
    const double rj = catchplan__rotor_joints, r = catchplan__tip_radius;
    const double c = cos(theta), s = sin(theta);
    double jt[3], jn[3], yt[3], yn[3];
    for (int j = 0; j < 3; ++j) {
        jt[j] = c * m[6 + j] - s * m[9 + j] + (j > 0 ? r : 0.0);
        jn[j] = s * m[6 + j] + c * m[9 + j];
    }
    const double l00 = sqrt(m[0] + rj), l10 = m[1] / l00, l20 = m[2] / l00;
    const double l11 = sqrt(m[3] + rj - l10 * l10), l21 = (m[4] - l20 * l10) / l11;
    const double l22 = sqrt(m[5] + rj - l20 * l20 - l21 * l21);
    yt[0] = jt[0] / l00;
    yt[1] = (jt[1] - l10 * yt[0]) / l11;
    yt[2] = (jt[2] - l20 * yt[0] - l21 * yt[1]) / l22;
    yn[0] = jn[0] / l00;
    yn[1] = (jn[1] - l10 * yn[0]) / l11;
    yn[2] = (jn[2] - l20 * yn[0] - l21 * yn[1]) / l22;
    W[0] = yt[0] * yt[0] + yt[1] * yt[1] + yt[2] * yt[2];
    W[1] = yt[0] * yn[0] + yt[1] * yn[1] + yt[2] * yn[2];
    W[2] = yn[0] * yn[0] + yn[1] * yn[1] + yn[2] * yn[2];
}

static inline double catchplan__sgn(double x) { return (double)((x > 0.0) - (x < 0.0)); }

/* The normal impulse at which c_n, rising from c0 along b_a up to p1 and along b_b after,
 * reaches level (catchplan.impulse._reach). */
static inline double catchplan__reach(double c0, double b_a, double b_b, double p1,
                                      double level) {
    const double c1 = c0 + b_a * (isinf(p1) ? 0.0 : p1);
    const double first = (level - c0) / b_a;
    if (isinf(p1) || first <= p1) return first;
    return p1 + (level - c1) / b_b;
}

/* The integral of c_n from 0 to p along the two pieces (catchplan.impulse._work_to). */
static inline double catchplan__work_to(double c0, double b_a, double b_b, double p1,
                                        double p) {
    const double x_a = p < p1 ? p : p1, x_b = p - p1 > 0.0 ? p - p1 : 0.0;
    const double c1 = c0 + b_a * x_a;
    return c0 * x_a + 0.5 * b_a * x_a * x_a + c1 * x_b + 0.5 * b_b * x_b * x_b;
}

/* Stronge's end of the impact: the restitution work e^2 times the compression's
 * (catchplan.impulse._stronge_end). */
static inline double catchplan__stronge_end(double c0, double b_a, double b_b, double p1,
                                            double p_c, double e) {
    const double want = -(e * e) * catchplan__work_to(c0, b_a, b_b, p1, p_c);
    const int in_a = p_c < p1;
    const double p1c = p1 < 1e300 ? p1 : 1e300;
    const double room_a = in_a ? 0.5 * b_a * (p1c - p_c) * (p1c - p_c) : 0.0;
    if (in_a && want <= room_a) return p_c + sqrt(2.0 * want / b_a);
    const double start = in_a ? p1 : p_c, c1 = in_a ? b_a * (p1c - p_c) : 0.0;
    return start + (-c1 + sqrt(c1 * c1 + 2.0 * b_b * (want - room_a))) / b_b;
}

/* The impulse (P[0] = P_t, P[1] = P_n) on the ball of a planar frictional impact with
 * contact-space inverse inertia K and relative velocity (ct0, cn0 < 0) before, in impulse
 * space with Coulomb friction: sliding that may stop, stick or reverse, at most two
 * linear pieces (catchplan.impulse.solve); law 0 Newton's restitution, 1 Stronge's. NaN
 * where the contact jams. */
static inline void catchplan__impact(double Ktt, double Ktn, double Knn, double ct0,
                                     double cn0, double mu, double e, int law, double P[2]) {
    const double r_a = -catchplan__sgn(ct0) * mu;
    const double a_a = Ktt * r_a + Ktn, b_a = Knn + Ktn * r_a;
    const double p1 = ct0 == 0.0 ? 0.0 : (a_a * ct0 < 0.0 ? -ct0 / a_a : INFINITY);
    const int sticks = fabs(Ktn) <= mu * Ktt;
    const double r_b = sticks ? -Ktn / Ktt : -catchplan__sgn(Ktn) * mu;
    const double b_b = Knn + Ktn * r_b;
    const int jam = (b_a <= 0.0 && p1 > 0.0) || (b_b <= 0.0 && isfinite(p1));
    const double p_c = catchplan__reach(cn0, b_a, b_b, p1, 0.0);
    const double p_f = law == 0 ? catchplan__reach(cn0, b_a, b_b, p1, -e * cn0)
                                : catchplan__stronge_end(cn0, b_a, b_b, p1, p_c, e);
    if (jam || isnan(p_f)) { P[0] = P[1] = NAN; return; }
    const double x_a = p_f < p1 ? p_f : p1, x_b = p_f - p1 > 0.0 ? p_f - p1 : 0.0;
    P[0] = r_a * x_a + r_b * x_b;
    P[1] = p_f;
}

/* The knock against finger R's own dynamics (catchplan.ball.models.MobilityBallModel):
 * out = alpha (raw), radicand, v_n, u_n, tip_x, tip_y, ball_y. */
static inline void catchplan__mobility_knock(double q1, double D, int law, double out[7]) {
    double g[9], W[3], P[2];
    catchplan__contact(q1, D, g);
    const double th = g[4], c = cos(th), s = sin(th);
    const double M = catchplan__M, k = catchplan__k;
    const double u_t = catchplan__V * s;
    const double v_ct = g[5] * c - g[6] * s + catchplan__speed * catchplan__tip_radius;
    catchplan__mobility(q1, th, W);
    catchplan__impact(W[0] + (1.0 + 1.0 / k) / M, W[1], W[2] + 1.0 / M, u_t - v_ct,
                      g[8] - g[7], catchplan__mu, catchplan__e, law, P);
    out[0] = -th + atan2(g[8] + P[1] / M, u_t + P[0] / M);
    out[1] = g[3];
    out[2] = g[7];
    out[3] = g[8];
    out[4] = g[0];
    out[5] = g[1];
    out[6] = g[2];
}

