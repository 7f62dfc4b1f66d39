//! Columnar logging: the rows of one entity gathered with their times and sent as one chunk
//! per entity and timeline set (`send_columns` with `TimeColumn`s), instead of one `log`
//! call per row.

use rerun::{RecordingStream, SerializationResult, SerializedComponentColumn, TimeColumn};

use super::{ReplayError, SIM_TIME, STEP};

/// Times of a set of rows: on both timelines (`step` and `sim_time`), or on `sim_time`
/// alone (the robot's motion between decision points).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Times {
    steps: Option<Vec<i64>>,
    secs: Vec<f64>,
}

impl Times {
    /// Rows on both timelines.
    pub fn stepped() -> Self {
        Self {
            steps: Some(Vec::new()),
            secs: Vec::new(),
        }
    }

    /// Rows on `sim_time` only.
    pub fn timed() -> Self {
        Self::default()
    }

    /// Adds a row at `step` (ignored for `timed`) and `t` seconds.
    pub fn push(&mut self, step: u32, t: f64) {
        if let Some(s) = &mut self.steps {
            s.push(i64::from(step));
        }
        self.secs.push(t);
    }

    pub fn len(&self) -> usize {
        self.secs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.secs.is_empty()
    }

    fn columns(&self) -> Vec<TimeColumn> {
        let mut out = Vec::with_capacity(2);
        if let Some(s) = &self.steps {
            out.push(TimeColumn::new_sequence(STEP, s.iter().copied()));
        }
        out.push(TimeColumn::new_duration_secs(
            SIM_TIME,
            self.secs.iter().copied(),
        ));
        out
    }
}

/// Sends the rows of `entity` at `times` (nothing when there are none); returns the rows.
pub fn send<I>(
    rec: &RecordingStream,
    entity: &str,
    times: &Times,
    columns: SerializationResult<I>,
) -> Result<usize, ReplayError>
where
    I: IntoIterator<Item = SerializedComponentColumn>,
{
    if times.is_empty() {
        return Ok(0);
    }
    rec.send_columns(entity, times.columns(), columns?)?;
    Ok(times.len())
}

/// Two column sets of the same rows as one (e.g. the per-row batches of the data and the
/// style, one value a row, that would otherwise be a static chunk of its own).
pub fn both<A, B>(
    a: SerializationResult<A>,
    b: SerializationResult<B>,
) -> SerializationResult<std::iter::Chain<A::IntoIter, B::IntoIter>>
where
    A: IntoIterator<Item = SerializedComponentColumn>,
    B: IntoIterator<Item = SerializedComponentColumn>,
{
    Ok(a?.into_iter().chain(b?))
}
