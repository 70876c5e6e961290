// The 8-bit belief propagation kernels, written once against a vector type V (included by
// bp_fast.cpp inside one namespace per instruction set, under the matching target pragma).
// V provides: T, kLanes, load, store, ones, zero, set1, adds, subs, min, add (wrapping), and
// select_less(b, best, dvec, idx): idx with the lanes where b < best replaced by dvec.

/// One checkerboard half-update of row y, colour c: the four outgoing messages of every pixel of
/// that colour, (3.49) min-sum with the truncated-linear distance transform in two passes.
/// Sender storage: a pixel's outgoing message to its right neighbour is kept at the sender.
/// kReach = 0: truncated linear (two passes); kReach > 0: truncated quadratic by the shift form
/// over |k| <= kReach (farther labels cannot beat the truncation, see Level::reach).
template <class V, int kReach>
void update_row(const RowView& r, int labels, size_t lanes, uint8_t* __restrict tmp) {
  using T = typename V::T;
  constexpr int N = V::kLanes;
  T* hb = reinterpret_cast<T*>(tmp);
  for (size_t i0 = 0; i0 < lanes; i0 += N) {
    const T sr = V::load(r.edges + 0 * lanes + i0), tr = V::load(r.edges + 1 * lanes + i0);
    const T sl = V::load(r.edges + 2 * lanes + i0), tl = V::load(r.edges + 3 * lanes + i0);
    const T sd = V::load(r.edges + 4 * lanes + i0), td = V::load(r.edges + 5 * lanes + i0);
    const T su = V::load(r.edges + 6 * lanes + i0), tu = V::load(r.edges + 7 * lanes + i0);
    T mr = V::ones(), ml = V::ones(), md = V::ones(), mu = V::ones();
    // Linear: the forward pass of the distance transform runs on the raw (saturated) sums h, and
    // the normalisation min(. - min h, t) comes after the backward pass: min(DT(h) - min h, t) =
    // DT(min(h - min h, t)), and a saturated h (>= 255 - 3t >= t above min h) cannot win.
    T fr = V::ones(), fl = V::ones(), fd = V::ones(), fu = V::ones();
    for (int d = 0; d < labels; ++d) {
      const size_t o = static_cast<size_t>(d) * lanes + i0;
      const T dd = V::load(r.data + o);
      const T a = V::load(r.from_left + o), b = V::load(r.from_right + o);
      const T cu = V::load(r.from_up + o), ed = V::load(r.from_down + o);
      const T t1 = V::adds(dd, V::adds(cu, ed)), t2 = V::adds(dd, V::adds(a, b));
      const T hr = V::adds(t1, a), hl = V::adds(t1, b), hd = V::adds(t2, cu), hu = V::adds(t2, ed);
      mr = V::min(mr, hr);
      ml = V::min(ml, hl);
      md = V::min(md, hd);
      mu = V::min(mu, hu);
      T* q = hb + 4 * d;
      if constexpr (kReach == 0) {
        fr = V::min(hr, V::adds(fr, sr));
        fl = V::min(hl, V::adds(fl, sl));
        fd = V::min(hd, V::adds(fd, sd));
        fu = V::min(hu, V::adds(fu, su));
        q[0] = fr;
        q[1] = fl;
        q[2] = fd;
        q[3] = fu;
      } else {
        q[0] = hr;
        q[1] = hl;
        q[2] = hd;
        q[3] = hu;
      }
    }
    if constexpr (kReach == 0) {
      // Backward pass and normalisation, written to the sender's outgoing messages.
      fr = V::ones();
      fl = V::ones();
      fd = V::ones();
      fu = V::ones();
      for (int d = labels - 1; d >= 0; --d) {
        const T* q = hb + 4 * d;
        const size_t o = static_cast<size_t>(d) * lanes + i0;
        fr = V::min(q[0], V::adds(fr, sr));
        fl = V::min(q[1], V::adds(fl, sl));
        fd = V::min(q[2], V::adds(fd, sd));
        fu = V::min(q[3], V::adds(fu, su));
        V::store(r.out_right + o, V::min(V::subs(fr, mr), tr));
        V::store(r.out_left + o, V::min(V::subs(fl, ml), tl));
        V::store(r.out_down + o, V::min(V::subs(fd, md), td));
        V::store(r.out_up + o, V::min(V::subs(fu, mu), tu));
      }
    } else {
      // g in place, then out(d) = min(g(d), min_k g(d +- k) + s k^2) with saturating s k^2.
      for (int d = 0; d < labels; ++d) {
        T* q = hb + 4 * d;
        q[0] = V::min(V::subs(q[0], mr), tr);
        q[1] = V::min(V::subs(q[1], ml), tl);
        q[2] = V::min(V::subs(q[2], md), td);
        q[3] = V::min(V::subs(q[3], mu), tu);
      }
      T pen[4][kReach];  // s k^2 per direction, k = 1..kReach
      const T slope[4] = {sr, sl, sd, su};
      for (int e = 0; e < 4; ++e) {
        const T two = V::adds(slope[e], slope[e]);
        T odd = slope[e], acc = slope[e];  // s (2k - 1), s k^2
        pen[e][0] = acc;
        for (int k = 1; k < kReach; ++k) {
          odd = V::adds(odd, two);
          acc = V::adds(acc, odd);
          pen[e][k] = acc;
        }
      }
      uint8_t* outs[4] = {r.out_right, r.out_left, r.out_down, r.out_up};
      for (int d = 0; d < labels; ++d) {
        const size_t o = static_cast<size_t>(d) * lanes + i0;
        for (int e = 0; e < 4; ++e) {
          T best = hb[4 * d + e];
          for (int k = 1; k <= kReach; ++k) {
            if (d - k >= 0) best = V::min(best, V::adds(hb[4 * (d - k) + e], pen[e][k - 1]));
            if (d + k < labels) best = V::min(best, V::adds(hb[4 * (d + k) + e], pen[e][k - 1]));
          }
          V::store(outs[e] + o, best);
        }
      }
    }
  }
}

/// argmin over the labels of data + the four incoming messages (lowest label on ties).
template <class V>
void decode_row(const RowView& r, int labels, size_t lanes, uint8_t* __restrict out) {
  using T = typename V::T;
  constexpr int N = V::kLanes;
  for (size_t i0 = 0; i0 < lanes; i0 += N) {
    T best = V::ones(), idx = V::zero(), dv = V::zero();
    const T one = V::set1(1);
    for (int d = 0; d < labels; ++d) {
      const size_t o = static_cast<size_t>(d) * lanes + i0;
      const T b = V::adds(V::load(r.data + o),
                          V::adds(V::adds(V::load(r.from_left + o), V::load(r.from_right + o)),
                                  V::adds(V::load(r.from_up + o), V::load(r.from_down + o))));
      idx = V::select_less(b, best, dv, idx);
      best = V::min(best, b);
      dv = V::add(dv, one);
    }
    V::store(out + i0, idx);
  }
}
