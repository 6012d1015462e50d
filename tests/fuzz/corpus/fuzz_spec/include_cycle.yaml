include: [base.yaml, self.yaml]
