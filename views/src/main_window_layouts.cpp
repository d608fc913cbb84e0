// SPDX-License-Identifier: GPL-3.0-or-later
// MainWindow's named layouts (main_window.h): saved to and restored from QSettings.
#include <qcustomplot.h>
#include <QDoubleSpinBox>
#include <QInputDialog>
#include <QMenu>
#include <QPushButton>
#include <QSettings>
#include <QSplitter>
#include <QStatusBar>
#include <QTabWidget>
#include <cmath>

#include "imuwb/views/attitude_plots.h"
#include "imuwb/views/main_window.h"
#include "imuwb/views/plot_style.h"
#include "imuwb/views/sensor_plots.h"

namespace imuwb::views {

namespace {
constexpr int kMaxLayoutName = 40;
QString group(const QString& name) { return "layouts/" + name; }
}  // namespace

QString MainWindow::layoutNameError(const QString& name) {
    const QString trimmed = name.trimmed();
    if (trimmed.isEmpty()) return "a layout needs a name (1 to 40 characters)";
    if (trimmed.size() > kMaxLayoutName)
        return QString("layout name \"%1\" is %2 characters: at most %3")
            .arg(trimmed.left(20) + "...")
            .arg(trimmed.size())
            .arg(kMaxLayoutName);
    if (trimmed.contains('/') || trimmed.contains('\\'))
        return QString("layout name \"%1\" has a / or \\: names are plain words").arg(trimmed);
    return {};
}

QList<QCustomPlot*> MainWindow::timePlots() const {
    return plots_->timePlots() + sensors_->timePlots();
}

QString MainWindow::saveLayout(const QString& name) {
    if (const QString error = layoutNameError(name); !error.isEmpty()) return error;
    QSettings settings;
    settings.remove(group(name.trimmed()));
    settings.beginGroup(group(name.trimmed()));
    settings.setValue("window_state", saveState());
    settings.setValue("split_state", split_->saveState());
    settings.setValue("plots_in_front", tabs_->currentIndex());
    settings.setValue("window_s", window_length_->value());
    settings.setValue("angles_180", fixed_angles_->isChecked());
    // One key per plot, "LOWER UPPER" where its y range is fixed (absent: autoscale).
    const QList<QCustomPlot*> plots = timePlots();
    for (int i = 0; i < plots.size(); ++i)
        if (yRangeFixed(plots[i]))
            settings.setValue(QString("fixed_y_range_%1").arg(i),
                              QString("%1 %2")
                                  .arg(plots[i]->yAxis->range().lower, 0, 'g', 17)
                                  .arg(plots[i]->yAxis->range().upper, 0, 'g', 17));
    settings.endGroup();
    rebuildLayoutsMenu();
    return {};
}

bool MainWindow::restoreLayout(const QString& name) {
    QSettings settings;
    if (!layoutNames().contains(name.trimmed())) return false;
    settings.beginGroup(group(name.trimmed()));
    restoreState(settings.value("window_state").toByteArray());
    split_->restoreState(settings.value("split_state").toByteArray());
    tabs_->setCurrentIndex(std::clamp(settings.value("plots_in_front", 0).toInt(), 0, 1));
    window_length_->setValue(settings.value("window_s", window_length_->value()).toDouble());
    fixed_angles_->setChecked(settings.value("angles_180", false).toBool());
    const QList<QCustomPlot*> plots = timePlots();
    for (int i = 0; i < plots.size(); ++i) {
        const QStringList r =
            settings.value(QString("fixed_y_range_%1").arg(i)).toString().split(' ');
        bool ok_low = false, ok_high = false;
        const double low = r.value(0).toDouble(&ok_low), high = r.value(1).toDouble(&ok_high);
        // A hand-edited or damaged entry is autoscale, never an empty or inverted axis.
        const bool fixed = r.size() == 2 && ok_low && ok_high && std::isfinite(low) &&
                           std::isfinite(high) && low < high;
        setYRangeFixed(plots[i], fixed);
        if (fixed) plots[i]->yAxis->setRange(low, high);
        plots[i]->replot();
    }
    settings.endGroup();
    return true;
}

void MainWindow::deleteLayout(const QString& name) {
    QSettings().remove(group(name.trimmed()));
    rebuildLayoutsMenu();
}

QStringList MainWindow::layoutNames() const {
    QSettings settings;
    settings.beginGroup("layouts");
    QStringList names = settings.childGroups();
    names.sort(Qt::CaseInsensitive);
    return names;
}

void MainWindow::rebuildLayoutsMenu() {
    layouts_menu_->clear();
    layouts_menu_->addAction("&Save layout as...", this, [this] {
        bool ok = false;
        const QString name =
            QInputDialog::getText(this, "Save layout", "Layout name:", QLineEdit::Normal, {}, &ok);
        if (!ok) return;
        if (const QString error = saveLayout(name); !error.isEmpty())
            warn("Layout", error);
        else
            statusBar()->showMessage("layout \"" + name.trimmed() + "\" saved", 5000);
    });
    const QStringList names = layoutNames();
    if (names.isEmpty()) {
        layouts_menu_->addAction("(no saved layouts)")->setEnabled(false);
        return;
    }
    layouts_menu_->addSeparator();
    for (const QString& name : names)
        layouts_menu_->addAction(name, this, [this, name] { restoreLayout(name); })
            ->setToolTip("restore this layout");
    QMenu* remove = layouts_menu_->addMenu("&Delete layout");
    for (const QString& name : names)
        remove->addAction(name, this, [this, name] { deleteLayout(name); });
}

}  // namespace imuwb::views
