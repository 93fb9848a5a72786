//! The DMP-MPC problem's rows and data: the window's points and row layout, the clarabel matrices
//! (P, A, b) and solver, the active-set rows, and the check of a solution (Eq. 2.30–2.34).

use super::*;

impl DmpMpc {
    /// DoF d's rows for the active-set solver, from the clarabel rows (A·z ≤ b, equalities
    /// A·z = b) written as nᵀz ≥ −b with n = −A (equalities kept as they are).
    pub(super) fn build_rows(&mut self, d: usize) {
        let n_soft = self.soft_orders.len();
        let horizon = self.config.horizon;
        let mut rows = std::mem::take(&mut self.ws.dual.rows);
        rows.clear();
        for (r, order) in [(2 * d, Order::Position), (2 * d + 1, Order::Velocity)] {
            rows.push(Row {
                basis: Some(order.index()),
                sign: 1.0,
                slack: None,
                b: self.ws.b[r],
                equality: true,
            });
        }
        for s in 0..n_soft {
            rows.push(Row {
                basis: None,
                sign: 0.0,
                slack: Some(s),
                b: 0.0,
                equality: false,
            });
        }
        for k in 0..self.ws.points.len() {
            let mut r = self.point_row(k) + d * self.rows_per_point(k);
            let soft: &[Order] = if k <= horizon { &self.soft_orders } else { &[] };
            for (i, &order) in soft.iter().chain(&self.hard_orders).enumerate() {
                let slack = (i < soft.len()).then_some(i);
                for (side, sign) in [(0, -1.0), (1, 1.0)] {
                    if self.ws.active[r + side] {
                        rows.push(Row {
                            basis: Some(k * 3 + order.index()),
                            sign,
                            slack,
                            b: -self.ws.b[r + side],
                            equality: false,
                        });
                    }
                }
                r += 2;
            }
        }
        let r = self.final_row() + 2 * d;
        for (side, sign) in [(0, -1.0), (1, 1.0)] {
            if self.ws.active[r + side] {
                rows.push(Row {
                    basis: Some(horizon * 3),
                    sign,
                    slack: None,
                    b: -self.ws.b[r + side],
                    equality: false,
                });
            }
        }
        self.ws.dual.used.fill(false);
        for row in &rows {
            if let Some(kb) = row.basis {
                self.ws.dual.used[kb] = true;
            }
        }
        self.ws.dual.rows = rows;
    }

    /// The widest window a horizon of `dx` in phase needs anywhere on [0, 1].
    pub(super) fn window_for(&self, dx: f64) -> usize {
        let kernels = self.nominal.kernels();
        let steps = 16 * self.n_kernels;
        (0..=steps)
            .map(|i| {
                let x = i as f64 / steps as f64;
                kernels
                    .support((x + self.config.horizon as f64 * dx).min(1.0))
                    .end
                    - kernels.support(x).start
            })
            .max()
            .unwrap_or(self.n_kernels)
            .min(self.n_kernels)
    }

    /// Sizes the buffers for window width `w`; the solver is rebuilt at the next solve.
    pub(super) fn resize(&mut self, w: usize) {
        let (dof, n_points) = (self.dof, self.ws.points.len());
        self.window = w;
        self.ws.window = w;
        self.ws.basis = vec![0.0; n_points * 3 * w];
        self.ws.gram = vec![0.0; w * w];
        self.p_values = Vec::with_capacity(dof * (w * (w + 1) / 2 + self.soft_orders.len()));
        self.q = vec![0.0; self.n_vars()];
        self.ws.x = vec![0.0; self.n_vars()];
        let m = self.n_rows();
        self.ws.active = vec![false; m];
        self.ws.b = vec![0.0; m];
        let per_weight = m - self.point_row(0) + 2;
        let per_slack = 1 + 2 * (self.config.horizon + 1);
        self.a_values =
            Vec::with_capacity(dof * (w * per_weight + self.soft_orders.len() * per_slack));
        self.solver = None;
    }

    pub(super) fn n_vars(&self) -> usize {
        self.dof * (self.window + self.soft_orders.len())
    }

    /// Constraint rows per DoF at point k: two per soft order (horizon points only), two per
    /// hard order.
    pub(super) fn rows_per_point(&self, k: usize) -> usize {
        let soft = if k <= self.config.horizon {
            self.soft_orders.len()
        } else {
            0
        };
        2 * (soft + self.hard_orders.len())
    }

    /// First row of point k: after the initial-state equalities and the slack bounds, the
    /// horizon points x₀..x_N, then the substeps.
    pub(super) fn point_row(&self, k: usize) -> usize {
        let dof = self.dof;
        let base = 2 * dof + dof * self.soft_orders.len();
        let full = self.config.horizon + 1;
        if k <= full {
            base + k * dof * self.rows_per_point(0)
        } else {
            base + full * dof * self.rows_per_point(0)
                + (k - full) * dof * self.rows_per_point(full)
        }
    }

    pub(super) fn final_row(&self) -> usize {
        self.point_row(self.ws.points.len())
    }

    pub(super) fn n_rows(&self) -> usize {
        self.final_row() + 2 * self.dof
    }

    pub(super) fn final_active(&self) -> bool {
        self.ws.points[self.config.horizon] >= 1.0 && self.config.final_tolerance.is_finite()
    }

    /// The goal band's centre for DoF d: the nominal end clamped into the hard position limits.
    pub(super) fn final_target(&self, d: usize) -> f64 {
        let end = self.ws.reference[(self.config.horizon * self.dof + d) * 3];
        match &self.config.hard.position {
            Some((lo, hi)) => end.max(lo[d]).min(hi[d]),
            None => end,
        }
    }

    /// b and the row activity. Rows, in order: y(x₀), ẏ(x₀) per DoF (equalities); −s ≤ 0 per
    /// slack; per point k (x₀..x_N, then the substeps) and DoF: (upper, lower) per soft order
    /// (horizon points only), then per hard order; the final band (upper, lower) per DoF. An
    /// inactive row is 0·x ≤ 1.
    pub(super) fn fill_b(&mut self, current: &Sample) {
        let dof = self.dof;
        for d in 0..dof {
            self.ws.b[2 * d] = current.y[d] - self.ws.reference[d * 3];
            self.ws.b[2 * d + 1] = current.yd[d] - self.ws.reference[d * 3 + 1];
            self.ws.active[2 * d] = true;
            self.ws.active[2 * d + 1] = true;
        }
        for r in 2 * dof..self.point_row(0) {
            self.ws.b[r] = 0.0;
            self.ws.active[r] = true;
        }
        for k in 0..self.ws.points.len() {
            let mut r = self.point_row(k);
            let with_soft = k <= self.config.horizon;
            for d in 0..dof {
                for (limits, hard) in [(&self.config.soft, false), (&self.config.hard, true)] {
                    let orders: &[Order] = match (hard, with_soft) {
                        (true, _) => &self.hard_orders,
                        (false, true) => &self.soft_orders,
                        (false, false) => &[],
                    };
                    for &order in orders {
                        let applies = k > 0 || order == Order::Acceleration;
                        let nom = self.ws.reference[(k * dof + d) * 3 + order.index()];
                        let (lo, hi) = match limits.get(order) {
                            Some((lo, hi)) => (lo[d], hi[d]),
                            None => (f64::NEG_INFINITY, f64::INFINITY),
                        };
                        let upper = applies && hi.is_finite();
                        let lower = applies && lo.is_finite();
                        self.ws.b[r] = if upper { hi - nom } else { 1.0 };
                        self.ws.b[r + 1] = if lower { nom - lo } else { 1.0 };
                        self.ws.active[r] = upper;
                        self.ws.active[r + 1] = lower;
                        r += 2;
                    }
                }
            }
        }
        let on = self.final_active();
        let tol = self.config.final_tolerance;
        let r = self.final_row();
        for d in 0..dof {
            let nom = self.ws.reference[(self.config.horizon * dof + d) * 3];
            let target = self.final_target(d);
            self.ws.b[r + 2 * d] = if on { target + tol - nom } else { 1.0 };
            self.ws.b[r + 2 * d + 1] = if on { nom - target + tol } else { 1.0 };
            self.ws.active[r + 2 * d] = on;
            self.ws.active[r + 2 * d + 1] = on;
        }
    }

    /// The Gram block Σ_{k≥1}[(1−λ)φφᵀ + λ·φ̇φ̇ᵀ] (lower triangle, row by row), shared by every DoF.
    pub(super) fn fill_gram(&mut self) {
        let w = self.window;
        let lambda = self.config.lambda;
        self.ws.gram.fill(0.0);
        for k in 1..=self.config.horizon {
            let row = &self.ws.basis[k * 3 * w..(k + 1) * 3 * w];
            let (pos, vel) = (&row[..w], &row[w..2 * w]);
            for j in 0..w {
                for i in 0..=j {
                    self.ws.gram[j * w + i] +=
                        (1.0 - lambda) * pos[i] * pos[j] + lambda * vel[i] * vel[j];
                }
            }
        }
    }

    /// P (upper triangle, column by column): per DoF the same dense W×W block
    /// 2·Σ_{k≥1}[(1−λ)φφᵀ + λ·φ̇φ̇ᵀ] + 2·ridge·I, then 2·slack_weight per slack. q = 0: the cost
    /// measures the plan against the nominal, which is the plan at Δw = 0.
    /// [`Self::fill_gram`] comes first; only clarabel reads P (the active set reads the Gram block).
    pub(super) fn fill_p(&mut self) {
        let w = self.window;
        self.p_values.clear();
        for _ in 0..self.dof {
            for j in 0..w {
                for i in 0..=j {
                    let ridge = if i == j { self.config.ridge } else { 0.0 };
                    self.p_values.push(2.0 * (self.ws.gram[j * w + i] + ridge));
                }
            }
        }
        for _ in 0..self.dof * self.soft_orders.len() {
            self.p_values.push(2.0 * self.config.slack_weight);
        }
    }

    /// A column by column, in the row order of [`Self::fill_b`]: the window weights of each DoF,
    /// then the slacks.
    pub(super) fn fill_a(&mut self) {
        let (dof, w) = (self.dof, self.window);
        let n_soft = self.soft_orders.len();
        let final_on = self.final_active();
        let horizon = self.config.horizon;
        self.a_values.clear();
        for d in 0..dof {
            for j in 0..w {
                self.a_values.push(self.ws.basis[j]);
                self.a_values.push(self.ws.basis[w + j]);
                for k in 0..self.ws.points.len() {
                    let basis = &self.ws.basis[k * 3 * w..(k + 1) * 3 * w];
                    let mut r = self.point_row(k) + d * self.rows_per_point(k);
                    let soft: &[Order] = if k <= horizon { &self.soft_orders } else { &[] };
                    for &order in soft.iter().chain(&self.hard_orders) {
                        let a = basis[order.index() * w + j];
                        self.a_values.push(if self.ws.active[r] { a } else { 0.0 });
                        self.a_values
                            .push(if self.ws.active[r + 1] { -a } else { 0.0 });
                        r += 2;
                    }
                }
                let a = if final_on {
                    self.ws.basis[horizon * 3 * w + j]
                } else {
                    0.0
                };
                self.a_values.push(a);
                self.a_values.push(-a);
            }
        }
        for d in 0..dof {
            for s in 0..n_soft {
                self.a_values.push(-1.0);
                for k in 0..=horizon {
                    let r = self.point_row(k) + d * self.rows_per_point(k) + 2 * s;
                    self.a_values
                        .push(if self.ws.active[r] { -1.0 } else { 0.0 });
                    self.a_values
                        .push(if self.ws.active[r + 1] { -1.0 } else { 0.0 });
                }
            }
        }
    }

    /// The sparsity pattern matching [`Self::fill_p`] and [`Self::fill_a`].
    pub(super) fn build_solver(&self) -> Option<DefaultSolver<f64>> {
        let (dof, w) = (self.dof, self.window);
        let n_soft = self.soft_orders.len();
        let nv = self.n_vars();
        let m = self.n_rows();
        let horizon = self.config.horizon;
        let mut colptr = Vec::with_capacity(nv + 1);
        let mut rowval = Vec::with_capacity(self.p_values.len());
        colptr.push(0);
        for d in 0..dof {
            for j in 0..w {
                rowval.extend(d * w..=d * w + j);
                colptr.push(rowval.len());
            }
        }
        for s in 0..dof * n_soft {
            rowval.push(dof * w + s);
            colptr.push(rowval.len());
        }
        let p = CscMatrix::new(nv, nv, colptr, rowval, self.p_values.clone());

        let mut colptr = Vec::with_capacity(nv + 1);
        let mut rowval = Vec::with_capacity(self.a_values.len());
        colptr.push(0);
        for d in 0..dof {
            for _ in 0..w {
                rowval.push(2 * d);
                rowval.push(2 * d + 1);
                for k in 0..self.ws.points.len() {
                    let per_point = self.rows_per_point(k);
                    let r = self.point_row(k) + d * per_point;
                    rowval.extend(r..r + per_point);
                }
                rowval.push(self.final_row() + 2 * d);
                rowval.push(self.final_row() + 2 * d + 1);
                colptr.push(rowval.len());
            }
        }
        for d in 0..dof {
            for s in 0..n_soft {
                rowval.push(2 * dof + d * n_soft + s);
                for k in 0..=horizon {
                    let r = self.point_row(k) + d * self.rows_per_point(k) + 2 * s;
                    rowval.push(r);
                    rowval.push(r + 1);
                }
                colptr.push(rowval.len());
            }
        }
        if rowval.len() != self.a_values.len() {
            return None;
        }
        let a = CscMatrix::new(m, nv, colptr, rowval, self.a_values.clone());
        let settings: DefaultSettings<f64> = DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .max_iter(100)
            .build()
            .ok()?;
        let cones = [ZeroConeT(2 * dof), NonnegativeConeT(m - 2 * dof)];
        DefaultSolver::new(&p, &self.q, &a, &self.ws.b, &cones, settings).ok()
    }

    /// Checks a solution against the hard limits, the final band and the initial state, by value.
    pub(super) fn check(&self, solution: &[f64], current: &Sample) -> bool {
        let (dof, w) = (self.dof, self.window);
        let horizon = self.config.horizon;
        let value = |k: usize, d: usize, order: Order| -> f64 {
            let basis =
                &self.ws.basis[(k * 3 + order.index()) * w..(k * 3 + order.index() + 1) * w];
            let delta: f64 = basis
                .iter()
                .zip(&solution[d * w..(d + 1) * w])
                .map(|(a, x)| a * x)
                .sum();
            self.ws.reference[(k * dof + d) * 3 + order.index()] + delta
        };
        let near = |v: f64, target: f64, tol: f64| {
            (v - target).abs() <= tol + CHECK_TOLERANCE * (1.0 + target.abs())
        };
        for d in 0..dof {
            if !near(value(0, d, Order::Position), current.y[d], 0.0)
                || !near(value(0, d, Order::Velocity), current.yd[d], 0.0)
            {
                return false;
            }
            for &order in &self.hard_orders {
                let Some((lo, hi)) = self.config.hard.get(order) else {
                    continue;
                };
                let first = if order == Order::Acceleration { 0 } else { 1 };
                for k in first..self.ws.points.len() {
                    let v = value(k, d, order);
                    if v > hi[d] + CHECK_TOLERANCE * (1.0 + hi[d].abs())
                        || v < lo[d] - CHECK_TOLERANCE * (1.0 + lo[d].abs())
                    {
                        return false;
                    }
                }
            }
            if self.final_active()
                && !near(
                    value(horizon, d, Order::Position),
                    self.final_target(d),
                    self.config.final_tolerance,
                )
            {
                return false;
            }
        }
        true
    }
}
