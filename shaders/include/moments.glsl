// Mean and variance as (count, mean, M2 = sum of squared deviations from the mean), merged with
// Chan et al.'s pairwise formula. Unlike sum / sum-of-squares this does not cancel
// catastrophically when the mean is large against the spread, and fp32 stays accurate over
// hundreds of thousands of values.
struct Moments {
  uint count;
  float mean;
  float m2;
  float unused;  // keeps the std430 stride at 16 bytes, the host's layout
};

Moments moments_empty() { return Moments(0u, 0.0, 0.0, 0.0); }

// Welford's update with one value.
Moments moments_push(Moments a, float v) {
  a.count += 1u;
  const float d = v - a.mean;
  a.mean += d / float(a.count);
  a.m2 += d * (v - a.mean);
  return a;
}

Moments moments_merge(Moments a, Moments b) {
  if (b.count == 0u) return a;
  if (a.count == 0u) return b;
  const uint n = a.count + b.count;
  const float d = b.mean - a.mean;
  const float wb = float(b.count) / float(n);
  a.mean += d * wb;
  a.m2 += b.m2 + d * d * float(a.count) * wb;
  a.count = n;
  return a;
}
