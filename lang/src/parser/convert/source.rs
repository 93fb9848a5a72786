//! Sources: `source` pairs → [`Source`] (per block, DMPs and their goals, objects, `fn`).

use pest::iterators::Pair;

use super::{Conv, Converter, kids};
use crate::ast::{
    Block, BlockSource, DmpRef, FnBody, FnSource, FtArg, FtValue, ObjectGoal, Source, SourceKind,
};
use crate::parser::Rule;

impl Converter<'_> {
    pub(super) fn source(&mut self, pair: &Pair<'_, Rule>) -> Conv<Source> {
        let inner = self.only(pair)?;
        match inner.as_rule() {
            Rule::simple_source => self.simple_source(&inner),
            Rule::block_sources => {
                let mut blocks = Vec::new();
                for entry in kids(&inner) {
                    let mut it = kids(&entry);
                    let name = self.next(&mut it, Rule::block_name, &entry)?;
                    let source = self.next(&mut it, Rule::simple_source, &entry)?;
                    blocks.push(BlockSource {
                        block: if name.as_str() == "position" {
                            Block::Position
                        } else {
                            Block::Orientation
                        },
                        block_span: self.span(&name),
                        source: self.simple_source(&source)?,
                        span: self.span(&entry),
                    });
                }
                Ok(Source {
                    kind: SourceKind::Blocks(blocks),
                    span: self.span(&inner),
                })
            }
            _ => Err(self.unexpected(&inner)),
        }
    }

    fn simple_source(&mut self, pair: &Pair<'_, Rule>) -> Conv<Source> {
        let inner = self.only(pair)?;
        let mut it = kids(&inner);
        let kind = match inner.as_rule() {
            Rule::src_zero => SourceKind::Zero,
            Rule::src_init => SourceKind::Init,
            Rule::src_ft_sensor => {
                self.next(&mut it, Rule::kw_ft_sensor, &inner)?;
                SourceKind::FtSensor(it.map(|p| self.ft_arg(&p)).collect::<Conv<_>>()?)
            }
            Rule::quantity => SourceKind::Constant(self.quantity(&inner)?),
            Rule::src_dmp => {
                self.next(&mut it, Rule::kw_dmp, &inner)?;
                let r = self.next(&mut it, Rule::dmp_ref, &inner)?;
                let mut dmp = self.dmp_ref(&r)?;
                for p in it {
                    dmp.goals.push(self.goal(&p)?);
                }
                SourceKind::Dmp(dmp)
            }
            Rule::src_dmp_mpc => {
                self.next(&mut it, Rule::kw_dmp_mpc, &inner)?;
                let r = self.next(&mut it, Rule::dmp_ref, &inner)?;
                let mut dmp = self.dmp_ref(&r)?;
                let mut args = Vec::new();
                for p in it {
                    if p.as_rule() == Rule::goal_arg {
                        dmp.goals.push(self.goal(&p)?);
                    } else {
                        args.push(self.arg(&p)?);
                    }
                }
                SourceKind::DmpMpc { dmp, args }
            }
            Rule::src_object => {
                self.next(&mut it, Rule::kw_object, &inner)?;
                let name = self.next(&mut it, Rule::ident, &inner)?;
                let name = self.ident(&name);
                let args = it.map(|p| self.arg(&p)).collect::<Conv<_>>()?;
                SourceKind::Object { name, args }
            }
            Rule::src_fn => SourceKind::Function(self.fn_source(&inner)?),
            _ => return Err(self.unexpected(&inner)),
        };
        Ok(Source {
            kind,
            span: self.span(&inner),
        })
    }

    /// One `ft_sensor(…)` setting: `key: quantity` or `key: word`.
    fn ft_arg(&mut self, pair: &Pair<'_, Rule>) -> Conv<FtArg> {
        let inner = self.only(pair)?;
        if inner.as_rule() == Rule::arg {
            let a = self.arg(&inner)?;
            return Ok(FtArg {
                key: a.key,
                value: FtValue::Quantity(a.value),
                span: a.span,
            });
        }
        let mut it = kids(&inner);
        let key = self.next(&mut it, Rule::ident, &inner)?;
        let word = self.next(&mut it, Rule::ident, &inner)?;
        Ok(FtArg {
            key: self.ident(&key),
            value: FtValue::Word(self.ident(&word)),
            span: self.span(&inner),
        })
    }

    fn dmp_ref(&mut self, pair: &Pair<'_, Rule>) -> Conv<DmpRef> {
        let mut it = kids(pair);
        let name = self.next(&mut it, Rule::ident, pair)?;
        Ok(DmpRef {
            name: self.ident(&name),
            part: it.next().map(|p| self.ident(&p)),
            goals: Vec::new(),
            span: self.span(pair),
        })
    }

    /// `goal: object(NAME, args…)`.
    fn goal(&mut self, pair: &Pair<'_, Rule>) -> Conv<ObjectGoal> {
        let mut it = kids(pair);
        self.next(&mut it, Rule::kw_goal, pair)?;
        let object = self.next(&mut it, Rule::src_object, pair)?;
        let mut parts = kids(&object);
        self.next(&mut parts, Rule::kw_object, &object)?;
        let name = self.next(&mut parts, Rule::ident, &object)?;
        let name = self.ident(&name);
        let args = parts.map(|p| self.arg(&p)).collect::<Conv<_>>()?;
        Ok(ObjectGoal {
            name,
            args,
            span: self.span(pair),
        })
    }

    fn fn_source(&mut self, pair: &Pair<'_, Rule>) -> Conv<FnSource> {
        let mut it = kids(pair);
        self.next(&mut it, Rule::kw_fn, pair)?;
        let param = self.next(&mut it, Rule::ident, pair)?;
        let body = match it.next() {
            Some(p) if p.as_rule() == Rule::expr_vector => {
                FnBody::Vector(kids(&p).map(|e| self.expr(&e, 0)).collect::<Conv<_>>()?)
            }
            Some(p) if p.as_rule() == Rule::expr => FnBody::Scalar(self.expr(&p, 0)?),
            _ => return Err(self.unexpected(pair)),
        };
        let unit = it.next().map(|u| self.unit(&u));
        Ok(FnSource {
            param: self.ident(&param),
            body,
            unit,
            span: self.span(pair),
        })
    }
}
