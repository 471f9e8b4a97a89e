//! The paper's published figures that a simulated flight is compared with: Tables 2 and 3 and
//! the position error rates of Fig. 3.

/// The paper's Table 2 times (s) and 1σ attitude errors (arcmin), φx, φy, φz. The φy entry at
/// 2613 s is printed 0.0386 (an OCR slip for 0.5386, by its neighbours).
pub const PAPER_TABLE2: [(u32, [f64; 3]); 7] = [
    (440, [1.035, 0.8812, 9.947]),
    (2240, [0.8378, 0.6709, 10.68]),
    (2365, [0.7874, 0.6042, 10.52]),
    (2411, [0.7324, 0.5366, 1.811]),
    (2613, [0.6787, 0.5386, 1.7135]),
    (2680, [0.6407, 0.4968, 1.2093]),
    (5228, [0.6228, 0.4506, 6.8907]),
];

/// The paper's Table 3 times (s) and 1σ gyro drifts (°/h), εx, εy, εz.
pub const PAPER_TABLE3: [(u32, [f64; 3]); 7] = [
    (440, [0.1025, 0.1004, 0.2080]),
    (2240, [0.0526, 0.0581, 0.2006]),
    (2365, [0.0495, 0.0582, 0.1973]),
    (2411, [0.0477, 0.0455, 0.1655]),
    (2613, [0.0459, 0.0456, 0.1640]),
    (2680, [0.0443, 0.0455, 0.1545]),
    (3600, [0.0447, 0.0474, 0.1529]),
];

/// The paper's position error rates (nmi/h): pure INS and integrated.
pub const PAPER_RATES: (f64, f64) = (10.0, 2.79);
