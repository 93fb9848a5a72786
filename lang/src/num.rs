//! [`num`]: the one float formatter of golden text (the IR printer and the expression printer).

/// Formats a float for golden text: fixed point with at most six decimals, trailing zeros
/// (and a trailing `.`) trimmed, `-0` written `0`; `NaN`, `inf` and `-inf` for the others.
pub fn num(v: f64) -> String {
    if v.is_nan() {
        return "NaN".to_string();
    }
    if v.is_infinite() {
        return if v > 0.0 { "inf" } else { "-inf" }.to_string();
    }
    let mut s = format!("{v:.6}");
    if s.contains('.') {
        let trimmed = s.trim_end_matches('0').trim_end_matches('.').len();
        s.truncate(trimmed);
    }
    if s == "-0" {
        s = "0".to_string();
    }
    s
}
