//! `robot` items: pairs → [`RobotDecl`].

use pest::iterators::Pair;

use super::{Conv, Converter, kids};
use crate::ast::{RobotDecl, RobotProp, RobotPropKind};
use crate::parser::Rule;

impl Converter<'_> {
    pub(super) fn robot(&mut self, pair: &Pair<'_, Rule>) -> Conv<RobotDecl> {
        let mut it = kids(pair);
        self.next(&mut it, Rule::kw_robot, pair)?;
        let name = self.next(&mut it, Rule::ident, pair)?;
        let mut broken = self.cuts_in(pair);
        let props = self.body(it, &mut broken, Self::robot_prop);
        Ok(RobotDecl {
            name: self.ident(&name),
            props,
            broken,
            span: self.span(pair),
        })
    }

    fn robot_prop(&mut self, p: &Pair<'_, Rule>) -> Conv<RobotProp> {
        let inner = self.only(p)?;
        let mut k = kids(&inner);
        let keyword = match k.next() {
            Some(kw) => self.span(&kw),
            None => return Err(self.unexpected(&inner)),
        };
        let kind = match inner.as_rule() {
            Rule::model_prop => {
                let s = self.next(&mut k, Rule::string, &inner)?;
                RobotPropKind::Model(self.string(&s))
            }
            Rule::base_prop => {
                let b = self.next(&mut k, Rule::ident, &inner)?;
                RobotPropKind::Base(self.ident(&b))
            }
            Rule::robot_joints => RobotPropKind::Joints(k.map(|j| self.ident(&j)).collect()),
            Rule::robot_frame => {
                let f = self.next(&mut k, Rule::ident, &inner)?;
                let l = self.next(&mut k, Rule::ident, &inner)?;
                RobotPropKind::Frame {
                    name: self.ident(&f),
                    link: self.ident(&l),
                }
            }
            Rule::home_prop => {
                let v = self.next(&mut k, Rule::vector, &inner)?;
                RobotPropKind::Home(self.vector(&v))
            }
            _ => return Err(self.unexpected(&inner)),
        };
        Ok(RobotProp {
            kind,
            keyword_span: keyword,
            span: self.span(&inner),
        })
    }
}
